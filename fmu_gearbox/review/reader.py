"""Reading a run log written by fmu_gearbox.runlog (read-only).

A finished file is read through its index: the summary gives channels, counts, metadata and
attachment offsets, and a time window reads only the chunks that overlap it (mcap's seeking
reader).  A file without a summary (a run killed with SIGKILL) is read in *stream mode*: every
record up to the last complete one is kept in memory and ``note`` says so; nothing raises.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GearboxError, ParameterError
from ..runlog.schema import Codec, Field


@dataclass
class AttachmentInfo:
    name: str
    media_type: str
    size: int


def to_ns(t_s: float | None) -> int | None:
    return None if t_s is None else int(round(float(t_s) * 1e9))


class RunLog:
    """One MCAP run log.  ``truncated``: no valid summary (stream mode), ``note`` says what was read."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.is_file():
            raise ParameterError(f"{self.path}: no such file")
        self.truncated = False
        self.note: str | None = None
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
        self.schemas = dict(summary.schemas)
        self.channels = dict(summary.channels)
        st = summary.statistics
        self.message_counts = {self.channels[cid].topic: n for cid, n in st.channel_message_counts.items()}
        self.message_count = st.message_count
        self.time_span_ns = (st.message_start_time, st.message_end_time)
        self.chunk_count = st.chunk_count
        self.metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        self.attachments = [AttachmentInfo(a.name, a.media_type, a.data_size) for a in summary.attachment_indexes]

    def _open_stream(self, cause: Exception) -> None:
        from mcap.records import Chunk
        from mcap.stream_reader import StreamReader, breakup_chunk

        self._reader = None
        self.truncated = True
        self.schemas, self.channels, self.metadata = {}, {}, {}
        self.attachments, self._attachment_data = [], {}
        messages, chunks, stop = [], 0, None
        size = self.path.stat().st_size
        with open(self.path, "rb") as f:
            try:
                for rec in StreamReader(f, emit_chunks=True).records:
                    if isinstance(rec, Chunk):
                        inner = breakup_chunk(rec)   # a torn chunk raises here: nothing of it is kept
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
        from mcap.records import Attachment, Channel, Message, Metadata, Schema

        if isinstance(rec, Message):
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
            try:   # mcap >= 1.4: inclusive bounds
                it = self._reader.iter_messages(topics=topics, starting_at=start_ns, ending_at=end_ns,
                                                log_time_order=True)
            except TypeError:
                it = self._reader.iter_messages(topics=topics, start_time=start_ns, log_time_order=True,
                                                end_time=None if end_ns is None else end_ns + 1)
            for _schema, channel, message in it:
                yield channel, message
            return
        wanted = None if topics is None else set(topics)
        for m in self._stream_messages:
            ch = self.channels[m.channel_id]
            if wanted is not None and ch.topic not in wanted:
                continue
            if (start_ns is not None and m.log_time < start_ns) or (end_ns is not None and m.log_time > end_ns):
                continue
            yield ch, m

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
    def instances(self) -> list[str]:
        """Logged FMU instances in channel order."""
        return [ch.metadata["instance"] for ch in self._channels_of_kind("batch")]

    def _channels_of_kind(self, kind: str):
        return [ch for _cid, ch in sorted(self.channels.items()) if ch.metadata.get("kind") == kind]

    def batch_channel(self, instance: str):
        for ch in self._channels_of_kind("batch"):
            if ch.metadata["instance"] == instance:
                return ch
        raise ParameterError(f"{self.path}: no FMU instance {instance!r} logged; instances: {', '.join(self.instances())}")

    def fields(self, instance: str) -> list[Field]:
        ch = self.batch_channel(instance)
        return [Field(d["variable"], d["field"], d["number"], d["type"], d.get("unit", ""), d.get("causality", ""))
                for d in json.loads(ch.metadata["variables"])]

    def codec(self, instance: str) -> Codec:
        if instance not in self._codecs:
            self._codecs[instance] = Codec(self.fields(instance))
        return self._codecs[instance]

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
                import difflib
                names = [f.variable for f in self.fields(inst)]
                close = difflib.get_close_matches(var, names, n=3)
                hint = f"; did you mean {', '.join(inst + '.' + c for c in close)}?" if close else ""
                raise ParameterError(f"{self.path}: signal {signal!r}: instance {inst!r} has no logged variable "
                                     f"{var!r}{hint}")
        raise ParameterError(f"{self.path}: signal {signal!r}: give it as INSTANCE.VARIABLE with one of the "
                             f"instances {', '.join(self.instances())} (e.g. {self.signals()[:1]})")

    def read_instance(self, instance: str, t_from_ns: int | None = None, t_to_ns: int | None = None,
                      variables: list[str] | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Full-rate samples of one instance in [t_from, t_to]: (t_ns, {variable: array}).

        Batch messages carry their first sample's time as log time, so the index query starts one
        batch span before ``t_from``; samples are then cut exactly."""
        ch = self.batch_channel(instance)
        codec = self.codec(instance)
        span = int(ch.metadata.get("batch_samples", "1")) * int(ch.metadata.get("sample_period_ns", "0"))
        start = None if t_from_ns is None else max(0, t_from_ns - span)
        ts, cols = [], []
        for _ch, msg in self.iter_messages([ch.topic], start, t_to_ns):
            t, c = codec.decode_batch(msg.data)
            ts.append(t)
            cols.append(c)
        names = [f.variable for f in codec.fields]
        want = names if variables is None else list(variables)
        idx = [names.index(v) for v in want]
        if not ts:
            return np.zeros(0, dtype=np.int64), {v: np.zeros(0) for v in want}
        t = np.concatenate(ts)
        keep = np.ones(len(t), dtype=bool)
        if t_from_ns is not None:
            keep &= t >= t_from_ns
        if t_to_ns is not None:
            keep &= t <= t_to_ns
        out = {v: np.concatenate([c[j] for c in cols])[keep] for v, j in zip(want, idx)}
        return t[keep], out

    def read(self, signals: list[str], t_from_ns: int | None = None, t_to_ns: int | None = None):
        """(t_ns, {signal: array}) for signals of one or more instances (the instances share the
        communication grid; instances with step multiples are aligned by time)."""
        by_inst: dict[str, list[str]] = {}
        for s in signals:
            inst, var = self.split(s)
            by_inst.setdefault(inst, []).append(var)
        t_ref, out = None, {}
        for inst, vars_ in by_inst.items():
            t, cols = self.read_instance(inst, t_from_ns, t_to_ns, vars_)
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
