"""A small MCAP writer (written from the MCAP specification, mcap.dev/spec) whose messages can be
added many at a time from numpy arrays.

Why not the ``mcap`` package's Writer: it handles one message per Python call (about 3.5 us
each, measured here), and a co-simulation at 10 kHz steps logs thousands of messages per
simulated second -- a 1 kHz plot channel per FMU instance and a frame-transform channel cost
more than the FMUs themselves.  Here a block of equal-length messages becomes one numpy record
array (opcode, length, channel, sequence, log time, publish time, payload) and its message-index
entries one arange, so the cost is that of copying the bytes.  Reading stays with the ``mcap``
package (review/), which also checks what is written here (CRCs, index, summary).

Chunks are compressed as their messages come (one streaming zstd or lz4 frame per chunk, the CRC
kept up alongside), so closing one -- at the end of a run, say -- only finishes its frame.

Layout: magic, Header, Schemas and Channels as registered, then Chunks (each followed by its
Message Index records), Metadata and Attachment records between chunks, Data End, and a summary
section (schemas, channels, statistics, chunk / attachment / metadata indexes, summary offsets),
Footer, magic -- the same records and order as the ``mcap`` package writes, so every MCAP reader
(Foxglove, the ``mcap`` CLI, mcap's Python reader) reads it.  Deterministic: the bytes depend only
on what is added, never on the wall clock.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

MAGIC = b"\x89MCAP0\r\n"
OP = {"header": 0x01, "footer": 0x02, "schema": 0x03, "channel": 0x04, "message": 0x05, "chunk": 0x06,
      "message_index": 0x07, "chunk_index": 0x08, "attachment": 0x09, "attachment_index": 0x0A,
      "statistics": 0x0B, "metadata": 0x0C, "metadata_index": 0x0D, "summary_offset": 0x0E, "data_end": 0x0F}
COMPRESSIONS = ("zstd", "lz4", "none")
MESSAGE_HEADER = 2 + 4 + 8 + 8          # channel id, sequence, log time, publish time


def _string(s: str) -> bytes:
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def _map(d: dict[str, str]) -> bytes:
    body = b"".join(_string(k) + _string(v) for k, v in d.items())
    return struct.pack("<I", len(body)) + body


def _record(opcode: int, content: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(content)) + content


# a Message record up to its payload: opcode, record length, channel id, sequence, log/publish time
_HEAD = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                  ("log_time", "<u8"), ("publish_time", "<u8")])
MESSAGE_RECORD = _HEAD.itemsize          # 31 bytes before the payload


class McapFile:
    """Write one MCAP file to a binary ``stream``.

    ``chunk_size``: uncompressed bytes after which a chunk is closed.  ``compression``: "zstd"
    (``level``: zstandard's level; 1 is fast and still shrinks the protobuf tags and slow
    signals), "lz4" or "none"."""

    def __init__(self, stream, chunk_size: int = 1 << 20, compression: str = "zstd", level: int = 1):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression: one of {', '.join(COMPRESSIONS)}, got {compression!r}")
        self.stream = stream
        self.chunk_size = int(chunk_size)
        self.compression = compression
        self._new_sink = self._sink_factory(compression, level)
        self.position = 0
        self.schemas: list[bytes] = []          # records, for the summary
        self.channels: list[bytes] = []
        self._next_schema = 1
        self._next_channel = 0
        self.message_count = 0
        self.channel_counts: dict[int, int] = {}
        self.start_time: int | None = None
        self.end_time = 0
        self.chunk_indexes: list[bytes] = []
        self.attachment_indexes: list[bytes] = []
        self.metadata_indexes: list[bytes] = []
        self.attachment_count = self.metadata_count = 0
        self._sink = None                       # the open chunk's records, compressed as they come
        self._size = 0
        self._index: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}   # channel -> (log times, offsets)
        self._chunk_start: int | None = None
        self._chunk_end = 0

    @staticmethod
    def _sink_factory(name: str, level: int):
        """A function making the sink of one chunk: records go in as they are added and are
        compressed then (a chunk's bytes are compressed while the run goes on, not all at its
        close -- at the end of a run only the last piece is left)."""
        if name == "zstd":
            import zstandard
            compressor = zstandard.ZstdCompressor(level=level)
            return lambda: _ChunkSink("zstd", compressor.compressobj(), zstandard.COMPRESSOBJ_FLUSH_BLOCK)
        if name == "lz4":
            import lz4.frame
            return lambda: _ChunkSink("lz4", lz4.frame.LZ4FrameCompressor())
        return lambda: _ChunkSink("", None)

    def _write(self, data: bytes) -> None:
        self.stream.write(data)
        self.position += len(data)

    # -- file start, schemas, channels ------------------------------------------------------------------
    def start(self, profile: str, library: str) -> None:
        self._write(MAGIC + _record(OP["header"], _string(profile) + _string(library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        sid = self._next_schema
        self._next_schema += 1
        rec = _record(OP["schema"], struct.pack("<H", sid) + _string(name) + _string(encoding)
                      + struct.pack("<I", len(data)) + bytes(data))
        self.schemas.append(rec)
        self._write(rec)
        return sid

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]) -> int:
        cid = self._next_channel
        self._next_channel += 1
        rec = _record(OP["channel"], struct.pack("<HH", cid, schema_id) + _string(topic) + _string(message_encoding)
                      + _map(metadata))
        self.channels.append(rec)
        self.channel_counts[cid] = 0
        self._write(rec)
        return cid

    # -- messages -------------------------------------------------------------------------------------
    def add_message(self, channel: int, log_time: int, data: bytes, sequence: int = 0) -> None:
        """One message (publish time = log time)."""
        payload = np.frombuffer(bytes(data), dtype=np.uint8)
        self.add_messages(channel, np.array([log_time], dtype=np.int64), payload[None, :], sequence)

    def add_messages(self, channel: int, log_times: np.ndarray, payloads: np.ndarray, first_sequence: int = 0) -> None:
        """Messages of equal length on one channel: ``payloads`` is (n, bytes) uint8 or a 1-d
        array of a fixed-size dtype (one element a message)."""
        n = len(log_times)
        if n == 0:
            return
        payloads = np.ascontiguousarray(payloads)
        raw = payloads.view(np.uint8).reshape(n, -1)
        frame = self.frame(n, raw.shape[1])
        frame[:, MESSAGE_RECORD:] = raw
        self.add_framed(channel, log_times, frame, first_sequence)

    @staticmethod
    def frame(n: int, payload_bytes: int) -> np.ndarray:
        """An (n, record bytes) uint8 array for n messages of ``payload_bytes``: a writer puts the
        payloads into ``frame[:, MESSAGE_RECORD:]`` and hands it to :meth:`add_framed` (one copy)."""
        return np.empty((n, MESSAGE_RECORD + payload_bytes), dtype=np.uint8)

    def add_framed(self, channel: int, log_times: np.ndarray, frame: np.ndarray, first_sequence: int = 0) -> None:
        """Messages whose payloads are in ``frame[:, MESSAGE_RECORD:]`` (see :meth:`frame`);
        publish time = log time, sequence numbers from ``first_sequence`` (mod 2^32)."""
        n, width = frame.shape
        if n == 0:
            return
        times = np.asarray(log_times, dtype=np.int64)
        head = np.empty(n, dtype=_HEAD)
        head["op"] = OP["message"]
        head["length"] = width - 9
        head["channel"] = channel
        head["sequence"] = (first_sequence + np.arange(n, dtype=np.int64)) & 0xFFFFFFFF
        head["log_time"] = times
        head["publish_time"] = times
        frame[:, :MESSAGE_RECORD] = head.view(np.uint8).reshape(n, MESSAGE_RECORD)
        done = 0
        while done < n:
            # as many as fit into the open chunk (at least one), so chunks stay near chunk_size
            # and a time window reads little
            k = min(n - done, max(1, (self.chunk_size - self._size) // width))
            part_t = times[done:done + k]
            offsets = self._size + np.arange(k, dtype=np.int64) * width
            if self._sink is None:
                self._sink = self._new_sink()
            self._sink.add(frame[done:done + k])
            self._size += k * width
            self._index.setdefault(channel, []).append((part_t, offsets))
            t0, t1 = int(part_t.min()), int(part_t.max())
            self._chunk_start = t0 if self._chunk_start is None else min(self._chunk_start, t0)
            self._chunk_end = max(self._chunk_end, t1)
            done += k
            if self._size >= self.chunk_size:
                self.close_chunk()
        self.start_time = int(times.min()) if self.start_time is None else min(self.start_time, int(times.min()))
        self.end_time = max(self.end_time, int(times.max()))
        self.message_count += n
        self.channel_counts[channel] = self.channel_counts.get(channel, 0) + n

    def settle(self) -> None:
        """Compress now what the open chunk's compressor holds back (the writer calls this when it
        has written a block of messages, so that closing the chunk at the end is quick)."""
        if self._sink is not None:
            self._sink.settle()

    def close_chunk(self) -> None:
        """Write the open chunk (if it holds any message) and its message indexes."""
        if self._sink is None:
            return
        sink, self._sink = self._sink, None
        name, data = sink.compression, sink.finish()
        content = (struct.pack("<QQQI", self._chunk_start, self._chunk_end, sink.size, sink.crc)
                   + _string(name) + struct.pack("<Q", len(data)))
        chunk_start = self.position
        # the record's length counts the compressed records after the fixed fields
        head = struct.pack("<BQ", OP["chunk"], len(content) + len(data)) + content
        self._write(head)
        self._write(data)
        chunk_length = self.position - chunk_start
        index_start = self.position
        offsets = {}
        for channel in sorted(self._index):
            pieces = self._index[channel]
            times = np.concatenate([t for t, _ in pieces])
            where = np.concatenate([o for _, o in pieces])
            entries = np.empty((len(times), 2), dtype="<u8")
            entries[:, 0], entries[:, 1] = times, where
            offsets[channel] = self.position
            self._write(_record(OP["message_index"], struct.pack("<HI", channel, entries.nbytes) + entries.tobytes()))
        index_length = self.position - index_start
        off_map = b"".join(struct.pack("<HQ", c, o) for c, o in offsets.items())
        self.chunk_indexes.append(_record(OP["chunk_index"], struct.pack(
            "<QQQQ", self._chunk_start, self._chunk_end, chunk_start, chunk_length)
            + struct.pack("<I", len(off_map)) + off_map + struct.pack("<Q", index_length) + _string(name)
            + struct.pack("<QQ", len(data), sink.size)))
        self._size, self._index = 0, {}
        self._chunk_start, self._chunk_end = None, 0

    # -- metadata, attachments ------------------------------------------------------------------------
    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self.close_chunk()
        rec = _record(OP["metadata"], _string(name) + _map(data))
        self.metadata_indexes.append(_record(OP["metadata_index"], struct.pack("<QQ", self.position, len(rec))
                                             + _string(name)))
        self._write(rec)
        self.metadata_count += 1

    def add_attachment(self, name: str, media_type: str, data: bytes, log_time: int = 0, create_time: int = 0) -> None:
        self.close_chunk()
        body = (struct.pack("<QQ", log_time, create_time) + _string(name) + _string(media_type)
                + struct.pack("<Q", len(data)) + bytes(data))
        rec = _record(OP["attachment"], body + struct.pack("<I", zlib.crc32(body)))
        self.attachment_indexes.append(_record(OP["attachment_index"], struct.pack(
            "<QQQQQ", self.position, len(rec), log_time, create_time, len(data)) + _string(name) + _string(media_type)))
        self._write(rec)
        self.attachment_count += 1

    # -- end ------------------------------------------------------------------------------------------
    def flush(self) -> None:
        """Close the open chunk and flush the stream: what is written so far survives a kill."""
        self.close_chunk()
        self.stream.flush()

    def finish(self) -> None:
        """Data End, the summary section, Footer and the closing magic (the stream stays open)."""
        self.close_chunk()
        self._write(_record(OP["data_end"], struct.pack("<I", 0)))
        summary_start = self.position
        counts = b"".join(struct.pack("<HQ", c, n) for c, n in sorted(self.channel_counts.items()))
        statistics = _record(OP["statistics"], struct.pack(
            "<QHIIIIQQ", self.message_count, len(self.schemas), len(self.channels), self.attachment_count,
            self.metadata_count, len(self.chunk_indexes), self.start_time or 0, self.end_time)
            + struct.pack("<I", len(counts)) + counts)
        groups = [(OP["schema"], self.schemas), (OP["channel"], self.channels), (OP["statistics"], [statistics]),
                  (OP["chunk_index"], self.chunk_indexes), (OP["attachment_index"], self.attachment_indexes),
                  (OP["metadata_index"], self.metadata_indexes)]
        summary = bytearray()
        offsets = bytearray()
        for opcode, records in groups:
            start = summary_start + len(summary)
            for r in records:
                summary += r
            offsets += _record(OP["summary_offset"], struct.pack("<BQQ", opcode, start,
                                                                 summary_start + len(summary) - start))
        summary_offset_start = summary_start + len(summary)
        footer_head = struct.pack("<BQQQ", OP["footer"], 8 + 8 + 4, summary_start, summary_offset_start)
        crc = zlib.crc32(bytes(summary) + bytes(offsets) + footer_head)
        self._write(bytes(summary) + bytes(offsets) + footer_head + struct.pack("<I", crc) + MAGIC)
        self.stream.flush()


class _ChunkSink:
    """One chunk's records: their CRC and size, and their compressed bytes (a streaming
    compressor, or the records themselves for "none")."""

    def __init__(self, compression: str, compressor, flush_block=None):
        self.compression = compression
        self._compressor = compressor
        self._flush_block = flush_block        # zstd's flush mode that ends a block, not the frame
        self._out: list[bytes] = []
        self.size = 0
        self.crc = 0
        if compression == "lz4":
            self._out.append(compressor.begin())

    def add(self, records: np.ndarray) -> None:
        """Records as a C-contiguous uint8 array (read here, not kept)."""
        view = memoryview(records).cast("B")
        self.size += len(view)
        self.crc = zlib.crc32(view, self.crc)
        piece = self._compressor.compress(view) if self._compressor is not None else bytes(view)
        if piece:
            self._out.append(piece)

    def settle(self) -> None:
        """Compress what the compressor holds back (zstd keeps up to a block of 128 KB): then
        closing the chunk has only what came since."""
        if self._flush_block is not None:
            piece = self._compressor.flush(self._flush_block)
            if piece:
                self._out.append(piece)

    def finish(self) -> bytes:
        """The chunk's compressed records (one zstd or lz4 frame)."""
        if self._compressor is not None:
            self._out.append(self._compressor.flush())
        return b"".join(self._out)
