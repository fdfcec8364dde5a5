"""Reading a run log written by fmu_gearbox.runlog (read-only).

A file that does not start with the MCAP magic bytes (empty, text, anything else) is refused
with a ParameterError naming it.  A finished file is read through its index: the summary gives
channels, counts, metadata and attachment offsets, and a time window reads only the chunks that
overlap it.  A file without a summary (a run killed with SIGKILL) is read in *stream mode*:
every record up to the last complete one is kept in memory and ``note`` says so.

Damage inside a file: every chunk is checked when it is read (its CRC, its decompression, its
records) and a chunk that fails is skipped -- the rest of the log is still read -- and named in
``notes`` (byte offset, time span, the error).  A message that does not decode (a batch
mangled inside an intact chunk) is skipped the same way.  So every review command works on
what is intact and says what it left out.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GearboxError, ParameterError, closest, path_argument
from ..runlog.schema import Codec, Field

MCAP_MAGIC = b"\x89MCAP0\r\n"


def check_mcap_file(path: Path) -> None:
    """ParameterError unless ``path`` is a file that starts with the MCAP magic bytes."""
    if path.is_dir():
        raise ParameterError(f"{path}: is a folder, not an MCAP run log")
    if not path.exists():
        raise ParameterError(f"{path}: no such file")
    if not path.is_file():
        import stat

        mode = path.stat().st_mode
        kind = ("a character device" if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode) else
                "a pipe" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
        raise ParameterError(f"{path}: not an MCAP file ({kind}, not a run log file); `fmu-gearbox run` writes run logs")
    with open(path, "rb") as f:
        head = f.read(len(MCAP_MAGIC))
    if not head:
        raise ParameterError(f"{path}: the file is empty (0 bytes), not an MCAP run log")
    if head != MCAP_MAGIC:
        shown = head[:8].decode("ascii", "replace") if head[:8].isascii() else head[:8].hex(" ")
        raise ParameterError(f"{path}: not an MCAP file (it starts with {shown!r}, an MCAP file with the bytes "
                             f"89 4D 43 41 50 30 0D 0A); `fmu-gearbox run` writes run logs")


def _span(start_ns: int, end_ns: int) -> str:
    return f"t = {start_ns / 1e9:.6g} .. {end_ns / 1e9:.6g} s"


@dataclass
class AttachmentInfo:
    name: str
    media_type: str
    size: int


def to_ns(t_s: float | None) -> int | None:
    return None if t_s is None else int(round(float(t_s) * 1e9))


def window_ns(t_from: float | None, t_to: float | None) -> tuple[int | None, int | None]:
    """A review time window [s] as ns; ParameterError for a bound that is not a finite number
    or a window that ends before it starts (every command that takes --from/--to)."""
    import math

    for name, value in (("--from", t_from), ("--to", t_to)):
        if value is not None and not math.isfinite(value):
            raise ParameterError(f"{name}: must be a finite number of seconds, got {value!r}")
    if t_from is not None and t_to is not None and t_to <= t_from:
        raise ParameterError(f"--from {t_from} / --to {t_to}: the window must end after it starts")
    return to_ns(t_from), to_ns(t_to)


def window_text(t_from_ns: int | None, t_to_ns: int | None, span_ns: tuple | None = None) -> str:
    """``[0.6, 0.9] s``: a window for messages.  An open end is ``start`` / ``end``, followed by
    its time from ``span_ns`` (the log's first and last message times) when that is known:
    ``[5, end (2)] s`` -- so a window past the end of a truncated log says where the log ends."""
    known = span_ns is not None and len(span_ns) == 2 and all(x is not None for x in span_ns)
    if known and span_ns[1] <= span_ns[0] and t_from_ns is None and t_to_ns is None:
        return "[start, end] s of a log that kept no samples in time"
    a = (f"start ({span_ns[0] / 1e9:g})" if known else "start") if t_from_ns is None else f"{t_from_ns / 1e9:g}"
    b = (f"end ({span_ns[1] / 1e9:g})" if known else "end") if t_to_ns is None else f"{t_to_ns / 1e9:g}"
    return f"[{a}, {b}] s"


def _joined(ts: list, cols: list, width: int):
    if len(ts) == 1:
        return ts[0], cols[0]
    return np.concatenate(ts), [np.concatenate([c[j] for c in cols]) for j in range(width)]


class RunLog:
    """One MCAP run log.  ``truncated``: no valid summary (stream mode), ``note`` says what was read."""

    def __init__(self, path: str | Path):
        self.path = path_argument(path, "path", "an MCAP run log")
        check_mcap_file(self.path)
        self.truncated = False
        self.note: str | None = None
        self.damage: list[str] = []          # chunks and messages skipped because they are damaged
        self._bad_chunks: set[int] = set()
        self._stream_messages: list | None = None
        self._codecs: dict[str, Codec] = {}
        try:
            self._open_indexed()
        except GearboxError:
            raise
        except Exception as exc:  # noqa: BLE001 - any failure of the index means: read the stream
            self._open_stream(exc)

    # -- opening -------------------------------------------------------------------------------------
    def _open_indexed(self) -> None:
        from mcap.reader import SeekingReader

        self._file = open(self.path, "rb")
        reader = SeekingReader(self._file)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError("the file has no summary section")
        self._reader = reader
        self._summary = summary
        self.schemas = dict(summary.schemas)
        self.channels = dict(summary.channels)
        st = summary.statistics
        self.message_counts = {self.channels[cid].topic: n for cid, n in st.channel_message_counts.items()}
        self.message_count = st.message_count
        self.time_span_ns = (st.message_start_time, st.message_end_time)
        self.chunk_count = st.chunk_count
        self.metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        try:
            self.header = reader.get_header()
        except Exception:  # noqa: BLE001 - only for messages
            self.header = None
        self.attachments = [AttachmentInfo(a.name, a.media_type, a.data_size) for a in summary.attachment_indexes]

    def _open_stream(self, cause: Exception) -> None:
        from mcap.records import Chunk
        from mcap.stream_reader import StreamReader, breakup_chunk

        self._reader = None
        self.header = None
        self.truncated = True
        self.schemas, self.channels, self.metadata = {}, {}, {}
        self.attachments, self._attachment_data = [], {}
        messages, chunks, stop = [], 0, None
        size = self.path.stat().st_size
        with open(self.path, "rb") as f:
            try:
                for rec in StreamReader(f, emit_chunks=True).records:
                    if isinstance(rec, Chunk):
                        try:   # a damaged chunk is skipped, the stream goes on
                            inner = breakup_chunk(rec, validate_crc=True)
                        except Exception as exc:  # noqa: BLE001 - CRC, zstd or record errors
                            self.damage.append(f"a damaged chunk ({_span(rec.message_start_time, rec.message_end_time)}) "
                                               f"was skipped: {type(exc).__name__}: {exc}")
                            continue
                        chunks += 1
                        for r in inner:
                            self._take(r, messages)
                    else:
                        self._take(rec, messages)
            except Exception as exc:  # noqa: BLE001 - the torn tail of a killed run
                stop = f"{type(exc).__name__}: {exc}"
        messages.sort(key=lambda m: (m.log_time, m.sequence))
        self._stream_messages = messages
        counts: dict[str, int] = {}
        for m in messages:
            topic = self.channels[m.channel_id].topic
            counts[topic] = counts.get(topic, 0) + 1
        self.message_counts = counts
        self.message_count = len(messages)
        self.time_span_ns = (messages[0].log_time, messages[-1].log_time) if messages else (0, 0)
        self.chunk_count = chunks
        why = stop or f"no summary section ({type(cause).__name__}: {cause})"
        self.note = (f"{self.path}: not a finished MCAP file ({size} bytes; {why}); read in stream mode: "
                     f"{len(messages)} messages in {chunks} complete chunks kept. "
                     f"`fmu-gearbox review recover` writes an indexed copy.")

    def _take(self, rec, messages: list) -> None:
        from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema

        if isinstance(rec, Header):
            self.header = rec
        elif isinstance(rec, Message):
            if rec.channel_id in self.channels:
                messages.append(rec)
        elif isinstance(rec, Channel):
            self.channels[rec.id] = rec
        elif isinstance(rec, Schema):
            self.schemas[rec.id] = rec
        elif isinstance(rec, Metadata):
            self.metadata[rec.name] = dict(rec.metadata)
        elif isinstance(rec, Attachment):
            self.attachments.append(AttachmentInfo(rec.name, rec.media_type, len(rec.data)))
            self._attachment_data[rec.name] = rec.data

    def close(self) -> None:
        if getattr(self, "_file", None) is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> "RunLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- messages ------------------------------------------------------------------------------------
    def iter_messages(self, topics=None, start_ns: int | None = None, end_ns: int | None = None):
        """(channel, message) in log-time order with start_ns <= log_time <= end_ns; through the index
        when the file has one."""
        topics = [topics] if isinstance(topics, str) else topics
        if self._reader is not None:
            yield from self._iter_indexed(topics, start_ns, end_ns)
            return
        wanted = None if topics is None else set(topics)
        for m in self._stream_messages:
            ch = self.channels[m.channel_id]
            if wanted is not None and ch.topic not in wanted:
                continue
            if (start_ns is not None and m.log_time < start_ns) or (end_ns is not None and m.log_time > end_ns):
                continue
            yield ch, m

    def _iter_indexed(self, topics, start_ns, end_ns):
        """Messages through the chunk index, each chunk read and checked on its own (CRC,
        decompression, records): a damaged one is skipped and noted in ``damage``.

        Streamed: the chunks are read in the order of their first message time and a message
        is handed on as soon as no chunk still unread can hold an earlier one (a merge), so
        what is held at a time is about one chunk, whatever the length of the log.  The order
        is (log time, chunk offset, position in the chunk), as a sort of everything would give."""
        import heapq

        from mcap.data_stream import ReadDataStream
        from mcap.records import Chunk, Message
        from mcap.stream_reader import breakup_chunk

        summary = self._summary
        wanted_ids = None
        if topics is not None:
            wanted_ids = {cid for cid, ch in self.channels.items() if ch.topic in set(topics)}
        indexes = []
        for index in summary.chunk_indexes:
            if start_ns is not None and index.message_end_time < start_ns:
                continue
            if end_ns is not None and index.message_start_time > end_ns:
                continue
            if wanted_ids is not None and index.message_index_offsets and \
                    not wanted_ids & set(index.message_index_offsets):
                continue
            indexes.append(index)
        indexes.sort(key=lambda i: (i.message_start_time, i.chunk_start_offset))
        heap: list = []
        for index in indexes:
            while heap and heap[0][0] < index.message_start_time:
                rec = heapq.heappop(heap)[3]
                yield self.channels[rec.channel_id], rec
            try:
                self._file.seek(index.chunk_start_offset + 1 + 8)
                records = breakup_chunk(Chunk.read(ReadDataStream(self._file)), validate_crc=True)
            except Exception as exc:  # noqa: BLE001 - CRC, zstd or record errors
                if index.chunk_start_offset not in self._bad_chunks:
                    self._bad_chunks.add(index.chunk_start_offset)
                    self.damage.append(f"the chunk at byte {index.chunk_start_offset} "
                                       f"({_span(index.message_start_time, index.message_end_time)}) is damaged and was "
                                       f"skipped: {type(exc).__name__}: {exc}")
                continue
            for k, rec in enumerate(records):
                if not isinstance(rec, Message) or rec.channel_id not in self.channels:
                    continue
                if wanted_ids is not None and rec.channel_id not in wanted_ids:
                    continue
                if (start_ns is not None and rec.log_time < start_ns) or (end_ns is not None and rec.log_time > end_ns):
                    continue
                heapq.heappush(heap, (rec.log_time, index.chunk_start_offset, k, rec))
            del records
        while heap:
            rec = heapq.heappop(heap)[3]
            yield self.channels[rec.channel_id], rec

    @property
    def notes(self) -> list[str]:
        """What a reader of the results must know: the truncation and every damaged part skipped."""
        return ([self.note] if self.note else []) + [f"{self.path}: {d}" for d in self.damage]

    def attachment(self, name: str) -> bytes:
        if self._reader is None:
            if name not in self._attachment_data:
                raise ParameterError(f"{self.path}: no attachment {name!r}")
            return self._attachment_data[name]
        for a in self._reader.iter_attachments():
            if a.name == name:
                return a.data
        raise ParameterError(f"{self.path}: no attachment {name!r}; attachments: {', '.join(x.name for x in self.attachments)}")

    # -- signals -------------------------------------------------------------------------------------
    # Tiers of one instance's data (runlog/logger.py): "interval" -- the plot-rate channel
    # /fmu/<instance> (one message per interval, values per the fields' rules); "step" -- the
    # every-step batches /fmu/<instance>/batch (written with every_step, and always by logs of
    # layout 1, issue 6); "internal" -- /fmu/<gearbox>/internal (the oversampled mesh forces).
    TIERS = ("internal", "step", "interval")
    _KIND = {"interval": "sample", "step": "batch", "internal": "internal"}

    def instances(self) -> list[str]:
        """Logged FMU instances in channel order."""
        out = []
        for ch in self._channels_of_kind("sample", "batch"):
            if ch.metadata["instance"] not in out:
                out.append(ch.metadata["instance"])
        return out

    def what_it_has(self) -> str:
        """The file's channels (topic, schema, encoding, messages) and writer, for messages."""
        chans = []
        for _cid, ch in sorted(self.channels.items()):
            schema = self.schemas.get(ch.schema_id)
            chans.append(f"{ch.topic} [{schema.name if schema else 'no schema'}, {ch.message_encoding}, "
                         f"{self.message_counts.get(ch.topic, 0)} messages]")
        shown = ", ".join(chans[:8]) + (f" and {len(chans) - 8} more" if len(chans) > 8 else "")
        h = self.header
        writer = (f"written by {h.library or 'an unnamed library'!r}{f', profile {h.profile!r}' if h.profile else ''}"
                  if h is not None else "its header unread")
        return f"{writer}; {len(chans)} channel{'s' if len(chans) != 1 else ''}{': ' + shown if chans else ''}"

    def require_run_log(self) -> None:
        """ParameterError unless the file holds fmu-gearbox FMU channels (an MCAP file of another
        tool is not a run log: say so and what it has)."""
        if not self.instances():
            if self.note and self.header is not None and "fmu-gearbox" in (self.header.library or ""):
                # our own writer's file, torn before its first channel: a killed run, not a foreign file
                raise ParameterError(f"{self.path}: a run log of fmu-gearbox cut off before its first FMU channel "
                                     f"({self.what_it_has()}): nothing logged survives")
            raise ParameterError(f"{self.path}: an MCAP file, but not a fmu-gearbox run log: no /fmu/<instance> "
                                 f"channel of FMU outputs ({self.what_it_has()}); `fmu-gearbox run` writes run logs")

    def _channels_of_kind(self, *kinds: str):
        return [ch for _cid, ch in sorted(self.channels.items()) if ch.metadata.get("kind") in kinds]

    def channel(self, instance: str, tier: str):
        """The channel of one instance's tier, or None."""
        for ch in self._channels_of_kind(self._KIND[tier]):
            if ch.metadata.get("instance") == instance:
                return ch
        if instance not in self.instances():
            raise ParameterError(f"{self.path}: no FMU instance {instance!r} logged; instances: "
                                 f"{', '.join(self.instances())}")
        return None

    def tiers(self, instance: str) -> list[str]:
        """The tiers logged for an instance, highest rate first."""
        return [t for t in self.TIERS if self.channel(instance, t) is not None]

    def default_tier(self, instance: str) -> str:
        """Every-step data when logged, else the interval channel (what `summary` and `export` read)."""
        return "step" if self.channel(instance, "step") is not None else "interval"

    def batch_channel(self, instance: str):
        """The channel that describes the instance's fields (every-step batches, else the interval channel)."""
        ch = self.channel(instance, self.default_tier(instance))
        if ch is None:
            raise ParameterError(f"{self.path}: no FMU instance {instance!r} logged; instances: "
                                 f"{', '.join(self.instances())}")
        return ch

    def rate_hz(self, instance: str, tier: str | None = None) -> float:
        """Samples per second of a tier (from its channel metadata)."""
        tier = tier or self.default_tier(instance)
        meta = self.channel(instance, tier).metadata
        if "rate_hz" in meta:
            return float(meta["rate_hz"])
        period = meta.get("sample_period_ns") or self.metadata.get("system", {}).get("sample_period_ns")
        if tier == "interval":          # layout 1: picked samples every plot_every-th step
            period = float(period) * int(meta.get("every", "1"))
        return 1e9 / float(period)

    def tier_meta(self, instance: str, tier: str) -> dict:
        ch = self.channel(instance, tier)
        return dict(ch.metadata) if ch is not None else {}

    def fields(self, instance: str, tier: str | None = None) -> list[Field]:
        ch = self.channel(instance, tier) if tier else self.batch_channel(instance)
        if ch is None:
            raise ParameterError(f"{self.path}: {instance}: no {tier} channel in this log")
        return [Field(d["variable"], d["field"], d["number"], d["type"], d.get("unit", ""), d.get("causality", ""))
                for d in json.loads(ch.metadata["variables"])]

    def rules(self, instance: str) -> dict[str, str]:
        """Variable -> its interval rule (runlog/intervals.py); empty for logs of layout 1."""
        ch = self.channel(instance, "interval")
        if ch is None:
            return {}
        return {d["variable"]: d["rule"] for d in json.loads(ch.metadata["variables"]) if "rule" in d}

    def codec(self, instance: str, tier: str | None = None) -> Codec:
        key = f"{instance}/{tier or self.default_tier(instance)}"
        if key not in self._codecs:
            self._codecs[key] = Codec(self.fields(instance, tier or self.default_tier(instance)))
        return self._codecs[key]

    def signals(self) -> list[str]:
        """Every logged signal as ``instance.variable``."""
        return [f"{inst}.{f.variable}" for inst in self.instances() for f in self.fields(inst)]

    def split(self, signal: str) -> tuple[str, str]:
        """``instance.variable`` -> (instance, variable); the variable may contain dots."""
        for inst in sorted(self.instances(), key=len, reverse=True):
            if signal.startswith(inst + "."):
                var = signal[len(inst) + 1:]
                if var in {f.variable for f in self.fields(inst)}:
                    return inst, var
                close = closest(var, [f.variable for f in self.fields(inst)])
                hint = f"; did you mean {inst}.{close}?" if close is not None else ""
                raise ParameterError(f"{self.path}: signal {signal!r}: instance {inst!r} has no logged variable "
                                     f"{var!r}{hint}")
        self.require_run_log()
        example = next(iter(self.signals()), None)
        raise ParameterError(f"{self.path}: signal {signal!r}: give it as INSTANCE.VARIABLE with one of the "
                             f"instances {', '.join(self.instances())}"
                             + (f" (e.g. {example}; `review info --signals` lists them)" if example else ""))

    def read_instance(self, instance: str, t_from_ns: int | None = None, t_to_ns: int | None = None,
                      variables: list[str] | None = None, tier: str | None = None
                      ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Samples of one instance in [t_from, t_to]: (t_ns, {variable: array}) of one tier
        (default :meth:`default_tier`).  Only the variables asked for are kept (the log is
        decoded block by block, see :meth:`iter_instance`): one signal of a long log costs its
        column, not the instance's every field."""
        want = self._wanted(instance, tier, variables)
        ts, parts = [], {v: [] for v in want}
        for t, cols in self.iter_instance(instance, t_from_ns, t_to_ns, want, tier):
            ts.append(t)
            for v in want:
                parts[v].append(cols[v])
        if not ts:
            return np.zeros(0, dtype=np.int64), {v: np.zeros(0) for v in want}
        return np.concatenate(ts), {v: np.concatenate(parts[v]) for v in want}

    def _wanted(self, instance, tier, variables) -> list[str]:
        tier = tier or self.default_tier(instance)
        ch = self.channel(instance, tier)
        if ch is None:
            raise ParameterError(f"{self.path}: {instance}: no {tier} data in this log (tiers: "
                                 f"{', '.join(self.tiers(instance))})")
        names = [f.variable for f in self.codec(instance, tier).fields]
        want = names if variables is None else list(variables)
        missing = [v for v in want if v not in names]
        if missing:
            raise ParameterError(f"{self.path}: {instance}: {tier} data has no {', '.join(missing)}")
        return want

    def iter_instance(self, instance: str, t_from_ns: int | None = None, t_to_ns: int | None = None,
                      variables: list[str] | None = None, tier: str | None = None, block_samples: int = 2048):
        """Blocks (t_ns, {variable: array}) of one instance's tier in time order, cut exactly to
        [t_from, t_to], about ``block_samples`` samples each: what a streaming statistic reads
        (memory bounded by a block and a chunk, whatever the length of the log).

        Batch messages carry their first sample's time as log time, so the index query starts one
        batch span before ``t_from``."""
        tier = tier or self.default_tier(instance)
        want = self._wanted(instance, tier, variables)
        ch = self.channel(instance, tier)
        codec = self.codec(instance, tier)
        names = [f.variable for f in codec.fields]
        idx = [names.index(v) for v in want]
        if tier == "interval":
            blocks = self._sample_blocks(instance, ch, codec, t_from_ns, t_to_ns, block_samples, idx)
        else:
            blocks = self._batch_blocks(instance, ch, codec, t_from_ns, t_to_ns, block_samples)
        for t, cols in blocks:
            keep = None
            if t_from_ns is not None and len(t) and t[0] < t_from_ns:
                keep = t >= t_from_ns
            if t_to_ns is not None and len(t) and t[-1] > t_to_ns:
                keep = (t <= t_to_ns) if keep is None else keep & (t <= t_to_ns)
            if keep is not None:
                t = t[keep]
                out = {v: cols[j][keep] for v, j in zip(want, idx)}
            else:
                out = {v: cols[j] for v, j in zip(want, idx)}
            if len(t):
                yield t, out

    def _batch_blocks(self, instance, ch, codec, t_from_ns, t_to_ns, block_samples):
        span = int(ch.metadata.get("batch_samples", "1")) * int(float(ch.metadata.get("sample_period_ns", "0")))
        start = None if t_from_ns is None else max(0, t_from_ns - span)
        ts, cols, n = [], [], 0
        for _ch, msg in self.iter_messages([ch.topic], start, t_to_ns):
            try:
                t, c = codec.decode_batch(msg.data)
            except Exception as exc:  # noqa: BLE001 - a mangled message inside an intact chunk
                self.damage.append(f"a {instance} batch message at t = {msg.log_time / 1e9:.6g} s does not decode "
                                   f"and was skipped: {type(exc).__name__}: {exc}")
                continue
            ts.append(t)
            cols.append(c)
            n += len(t)
            if n >= block_samples:
                yield _joined(ts, cols, len(codec.fields))
                ts, cols, n = [], [], 0
        if ts:
            yield _joined(ts, cols, len(codec.fields))

    def _sample_blocks(self, instance, ch, codec, t_from_ns, t_to_ns, block_samples, columns=None):
        """The interval channel: every Sample message has one layout, so a block of messages'
        bytes is decoded together as one numpy record array."""
        size = codec.sample_dtype.itemsize
        times, datas = [], []
        for _ch, msg in self.iter_messages([ch.topic], t_from_ns, t_to_ns):
            if len(msg.data) != size:
                self.damage.append(f"a {instance} sample message at t = {msg.log_time / 1e9:.6g} s has "
                                   f"{len(msg.data)} bytes, not {size}, and was skipped")
                continue
            times.append(msg.log_time)
            datas.append(msg.data)
            if len(times) >= block_samples:
                _t, cols = codec.decode_samples(b"".join(datas), columns)
                yield np.array(times, dtype=np.int64), cols
                times, datas = [], []
        if times:
            _t, cols = codec.decode_samples(b"".join(datas), columns)
            yield np.array(times, dtype=np.int64), cols

    def read(self, signals: list[str], t_from_ns: int | None = None, t_to_ns: int | None = None,
             tier: str | None = None):
        """(t_ns, {signal: array}) for signals of one or more instances (the instances share the
        communication grid; instances with step multiples are aligned by time)."""
        by_inst: dict[str, list[str]] = {}
        for s in signals:
            inst, var = self.split(s)
            by_inst.setdefault(inst, []).append(var)
        t_ref, out = None, {}
        for inst, vars_ in by_inst.items():
            t, cols = self.read_instance(inst, t_from_ns, t_to_ns, vars_, tier=tier)
            if t_ref is None:
                t_ref = t
            elif len(t) != len(t_ref) or not np.array_equal(t, t_ref):
                common, ia, ib = np.intersect1d(t_ref, t, return_indices=True)
                out = {k: v[ia] for k, v in out.items()}
                cols = {k: v[ib] for k, v in cols.items()}
                t_ref = common
            for v, arr in cols.items():
                out[f"{inst}.{v}"] = arr
        return (t_ref if t_ref is not None else np.zeros(0, dtype=np.int64)), {s: out[s] for s in signals}

    def unit(self, signal: str) -> str:
        inst, var = self.split(signal)
        return next(f.unit for f in self.fields(inst) if f.variable == var)

    def gearboxes(self) -> dict[str, dict]:
        """Gearbox instance -> its stored description (runlog/gearinfo.py)."""
        out = {}
        for name, meta in self.metadata.items():
            if name.startswith("gearbox/") and "json" in meta:
                out[name[len("gearbox/"):]] = json.loads(meta["json"])
        order = self.instances()
        return {k: out[k] for k in sorted(out, key=lambda k: order.index(k) if k in order else len(order))}

    def info(self) -> dict:
        """The `review info` document."""
        chans = []
        for cid, ch in sorted(self.channels.items()):
            schema = self.schemas.get(ch.schema_id)
            chans.append({"topic": ch.topic, "schema": schema.name if schema else "", "encoding": ch.message_encoding,
                          "messages": self.message_counts.get(ch.topic, 0),
                          **({"fields": len(json.loads(ch.metadata["variables"]))} if "variables" in ch.metadata else {})})
        return {"file": str(self.path), "size_bytes": self.path.stat().st_size, "truncated": self.truncated,
                "note": self.note, "messages": self.message_count, "chunks": self.chunk_count,
                "time_span_s": [self.time_span_ns[0] / 1e9, self.time_span_ns[1] / 1e9],
                "channels": chans, "metadata": self.metadata,
                "attachments": [{"name": a.name, "media_type": a.media_type, "bytes": a.size} for a in self.attachments]}


def envelope_window(log: RunLog, t_from_ns: int | None, t_to_ns: int | None) -> tuple[int, int]:
    """The window [t0, t1] ns an envelope's bins cover: the asked window cut to the log's span
    (an open end is the log's first or last message), so no bin is spent where there is no data."""
    first, last = (int(x) for x in log.time_span_ns)
    t0 = first if t_from_ns is None else max(int(t_from_ns), first)
    t1 = last if t_to_ns is None else min(int(t_to_ns), last)
    return t0, max(t1, t0 + 1)


def read_envelope(log: RunLog, instance: str, t_from_ns: int | None = None, t_to_ns: int | None = None,
                  variables: list[str] | None = None, tier: str | None = None, bins: int | None = None):
    """The min/max envelope (review/envelope.py ``TimeBins``) of variables of one instance in
    [t_from, t_to], read block by block: memory bounded by ``bins``, whatever the window's
    length; every sample is kept when the window has no more samples than bins."""
    from .envelope import DEFAULT_BINS, TimeBins

    want = log._wanted(instance, tier, variables)
    env = TimeBins(*envelope_window(log, t_from_ns, t_to_ns), want, bins or DEFAULT_BINS)
    for t, cols in log.iter_instance(instance, t_from_ns, t_to_ns, want, tier):
        env.feed(t, cols)
    return env
