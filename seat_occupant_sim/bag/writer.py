"""An MCAP writer whose files have the shape rosbag2's MCAP storage (Jazzy) gives them.

What ``ros2 bag info/play`` and Foxglove rely on, and this writer reproduces: profile ``ros2``;
one schema per type, encoding ``ros2msg``, the concatenated ``.msg`` text (definitions.py);
channels with message encoding ``cdr`` and metadata ``offered_qos_profiles`` (version-9 YAML)
and ``topic_type_hash``; messages with log (receive) and publish times; a ``rosbag2`` metadata
record holding ``serialized_metadata`` (the bag's metadata.yaml) and ``ROS_DISTRO``; a summary
with schemas, channels, statistics, chunk and metadata indexes and summary offsets.

Every record except a message goes through mcap's own record classes. Message records are
framed here: ``mcap.writer.Writer.add_message`` works message by message in Python, which
alone would bound an offline replay's speed (input copy plus occupant state a sample), while
``write_rows`` frames a whole block of rows with numpy. Schemas and channels are written at top
level as soon as they are added, so even a file cut off in its first chunk names its topics.

The file is unbuffered: each chunk reaches the kernel when it is finished, so a process killed
with -9 leaves a file readable up to its last complete chunk. Chunk CRCs are kept so readers can
tell a damaged chunk from a good one. ``background=True`` hands finished chunks to a thread of
their own (compression, CRC and the disk release the GIL, so a producer faster than one core's
compression keeps stepping meanwhile); the file's bytes are the same, only a kill loses the
chunks still queued as well.
"""

from __future__ import annotations

import os
import struct
import zlib
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata,
                          MetadataIndex, Schema, Statistics, SummaryOffset)

from seat_occupant_sim.bag.bag_metadata import FileEntry, TopicEntry, bag_metadata, dump
from seat_occupant_sim.bag.definitions import DefinitionSource, MessageDefinition, full_type_name
from seat_occupant_sim.bag.cut_off import CutOffFile, index_cut_off
from seat_occupant_sim.bag.qos import QosProfile, dump_profiles, parse_profiles
from seat_occupant_sim.in_order_thread import InOrderThread

MAGIC = b'\x89MCAP0\r\n'
COMPRESSIONS = ('none', 'lz4', 'zstd')
DEFAULT_CHUNK_SIZE = 768 * 1024          # the mcap C++ library's default, which rosbag2 uses
DEFAULT_COMPRESSION = 'zstd'
# The mcap library's "Fast" level (rosbag2's zstd_fast preset takes "Fastest", -5): on our
# state rows half the CPU of level 1 for 6 % larger chunks, which also decompress 2.5x faster
# (docs/performance.md); recording and replay --out are CPU-bound, not disk-bound.
ZSTD_LEVEL = -3
LIBRARY = 'seat_occupant_sim (rosbag2 storage_mcap layout, mcap-python records)'
_MESSAGE_HEAD = struct.Struct('<BQHIQQ')  # opcode, length, channel, sequence, log, publish
_HEAD_DTYPE = np.dtype([('opcode', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                        ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8')])
_INDEX_HEAD = struct.Struct('<BQHI')      # opcode, length, channel, records length
_QUEUED_CHUNKS = 8                         # background: finished chunks waiting at most


@dataclass
class _Topic(TopicEntry):
    channel_id: int = 0


def _records(*records: Any) -> bytes:
    builder = RecordBuilder()
    for record in records:
        record.write(builder)
    return builder.end()


# A provisional end: data end, a footer without summary, the magic. Readers that insist on the
# end magic (rosbags) read a file that ends in it, by scanning its records.
_PROVISIONAL_END = _records(DataEnd(data_section_crc=0),
                            Footer(summary_start=0, summary_offset_start=0, summary_crc=0)) + MAGIC


class _UnbufferedFile:
    """Write-through file (nothing to lose in user space on a crash); loops on short writes.

    Each write puts the provisional end after the data, where the next write overwrites it, so
    a process killed between writes leaves a complete MCAP file (without summary).
    """

    def __init__(self, path: Path, overwrite: bool, at: int | None = None) -> None:
        """``at``: write into the existing file from there on (finalising a cut-off file)."""
        flags = os.O_WRONLY | (0 if at is not None else
                               os.O_CREAT | (os.O_TRUNC if overwrite else os.O_EXCL))
        self._fd = os.open(path, flags, 0o644)
        self.position = at or 0

    def write(self, data: bytes) -> None:
        self._write_at(self.position, data + _PROVISIONAL_END)
        self.position += len(data)

    def _write_at(self, position: int, data: bytes) -> None:
        view = memoryview(data)
        while view:
            written = os.pwrite(self._fd, view, position)
            view, position = view[written:], position + written

    def close(self, finalised: bool) -> None:
        """Close; a finalised file loses the provisional end after its footer. An abandoned
        one (a failed write may have cut it) gets it back where its data ends, if it can."""
        if self._fd < 0:
            return
        try:
            if not finalised:
                self._write_at(self.position, _PROVISIONAL_END)
            os.ftruncate(self._fd, self.position + (0 if finalised else len(_PROVISIONAL_END)))
        except OSError:
            pass                                   # a full or failing disk: keep what is there
        finally:
            os.close(self._fd)
            self._fd = -1


class _Chunk:
    """The open chunk: record bytes, per-channel (log time, offset) index, time range."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.size = 0
        self.count = 0
        self.start = 2 ** 64 - 1
        self.end = 0
        self.times: dict[int, list[int]] = defaultdict(list)          # single messages
        self.offsets: dict[int, list[int]] = defaultdict(list)
        self.row_times: dict[int, list[np.ndarray]] = defaultdict(list)  # write_rows blocks
        self.row_offsets: dict[int, list[np.ndarray]] = defaultdict(list)

    def index(self, channel_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(log times, offsets) of one channel's messages in this chunk."""
        times = self.row_times[channel_id] + [np.array(self.times[channel_id], np.int64)]
        offsets = self.row_offsets[channel_id] + [np.array(self.offsets[channel_id], np.int64)]
        return np.concatenate(times), np.concatenate(offsets)


class Ros2McapWriter:
    """Write serialized CDR messages into a rosbag2-shaped MCAP file.

    ``add_topic`` once per topic, then ``write`` (one message) or ``write_rows`` (a block of
    rows, one message per topic per row), ``close`` to finalise. Times are int nanoseconds.
    Refuses to overwrite an existing file unless ``overwrite=True``. OSError from the disk
    propagates; the file then stays readable up to its last complete chunk. ``cut_off=True``
    takes up a file a killed writer left without summary (cut_off.py), so that ``close``
    finalises what it holds. ``background=True``: finished chunks are written by a thread
    (module docstring); a disk error then raises at a later write, ``flush`` or ``close``.
    """

    def __init__(self, path: str | os.PathLike, *, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 compression: str = DEFAULT_COMPRESSION, overwrite: bool = False,
                 definitions: DefinitionSource | None = None,
                 custom_data: dict[str, str] | None = None, cut_off: bool = False,
                 background: bool = False) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression must be one of {COMPRESSIONS}, got {compression!r}')
        if chunk_size < 1024:
            raise ValueError(f'chunk_size must be at least 1024 bytes, got {chunk_size}')
        self.path = Path(path)
        self.chunk_size = int(chunk_size)
        self.compression = compression
        self._compress = _compressor(compression)
        self._definitions = definitions or DefinitionSource()
        self.custom_data = dict(custom_data or {})     # stored in the rosbag2 metadata
        self._schemas: dict[str, Schema] = {}
        self._texts: dict[str, str] = {}
        self._channels: list[Channel] = []
        self._topics: dict[str, _Topic] = {}
        self._by_channel: dict[int, _Topic] = {}
        self._encoders: dict[str, Any] = {}
        self._chunk = _Chunk()
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._start = 2 ** 64 - 1
        self._end = 0
        self.message_count = 0
        self.closed = False
        self._thread = (InOrderThread(self._write_chunk, _QUEUED_CHUNKS, 'mcap-chunks')
                        if background else None)
        if cut_off:
            found = index_cut_off(self.path)
            self._file = _UnbufferedFile(self.path, overwrite, at=found.data_end)
            self._take_up(found)
        else:
            self._file = _UnbufferedFile(self.path, overwrite)
            self._file.write(MAGIC)
            self._emit(Header(profile='ros2', library=LIBRARY))

    def _take_up(self, found: CutOffFile) -> None:
        """The state the killed writer had at its last complete chunk."""
        schemas = {schema.id: schema for schema in found.schemas}
        for schema in found.schemas:
            self._schemas[schema.name] = schema
            self._texts[schema.name] = schema.data.decode()
        for channel in found.channels:
            self._channels.append(channel)
            self._topics[channel.topic] = self._by_channel[channel.id] = _Topic(
                channel.topic, schemas[channel.schema_id].name,
                tuple(parse_profiles(channel.metadata.get('offered_qos_profiles', '')))
                or (QosProfile(),), channel.metadata.get('topic_type_hash', ''),
                count=found.counts.get(channel.id, 0), channel_id=channel.id)
        self._chunk_indexes = found.chunk_indexes
        self.message_count = sum(found.counts.values())
        for index in found.chunk_indexes:
            self._start = min(self._start, index.message_start_time)
            self._end = max(self._end, index.message_end_time)

    @property
    def bytes_written(self) -> int:
        """Bytes handed to the kernel so far (the open chunk is not among them)."""
        self._written()
        return self._file.position

    @property
    def time_range(self) -> tuple[int, int]:
        """(first, last) log time of the messages in finished chunks; (0, 0) before any."""
        self._written()
        return (self._start, self._end) if self._chunk_indexes else (0, 0)

    @property
    def topics(self) -> dict[str, int]:
        """Registered topic name -> channel id."""
        return {name: t.channel_id for name, t in self._topics.items()}

    def add_topic(self, topic: str, type_name: str, *,
                  qos_profiles: Sequence[QosProfile] = (QosProfile(),),
                  definition: MessageDefinition | None = None) -> int:
        """Register a topic (and its type's schema on first use); returns the channel id.

        ``definition`` overrides the ``.msg`` lookup, e.g. to copy a schema from another log.
        """
        name = _absolute(topic)
        if name in self._topics:
            raise ValueError(f'topic {name} is already registered')
        type_name = full_type_name(type_name)
        definition = definition or self._definitions.get(type_name)
        if type_name not in self._schemas:
            schema = Schema(id=len(self._schemas) + 1, name=type_name,
                            encoding=definition.encoding, data=definition.text.encode())
            self._schemas[type_name] = schema
            self._texts[type_name] = definition.text
            self._emit(schema)
        profiles = tuple(qos_profiles) or (QosProfile(),)
        channel = Channel(id=len(self._channels) + 1, topic=name, message_encoding='cdr',
                          schema_id=self._schemas[type_name].id,
                          metadata={'offered_qos_profiles': dump_profiles(profiles),
                                    'topic_type_hash': definition.type_hash})
        self._channels.append(channel)
        self._emit(channel)
        self._topics[name] = self._by_channel[channel.id] = _Topic(
            name, type_name, profiles, definition.type_hash, channel_id=channel.id)
        return channel.id

    def topic_count(self, topic: str) -> int:
        """Messages written on a registered topic (the open chunk's included)."""
        return self._topics[_absolute(topic)].count

    def channel_id(self, topic: str) -> int:
        """Channel id of a registered topic (KeyError if it is not)."""
        return self._topics[_absolute(topic)].channel_id

    def write(self, channel_id: int, data: bytes, log_time: int,
              publish_time: int | None = None, sequence: int = 0) -> None:
        """Append one serialized message."""
        topic = self._by_channel[channel_id]
        chunk = self._chunk
        chunk.times[channel_id].append(log_time)
        chunk.offsets[channel_id].append(chunk.size)
        chunk.parts.append(_MESSAGE_HEAD.pack(
            Opcode.MESSAGE, 22 + len(data), channel_id, sequence, log_time,
            log_time if publish_time is None else publish_time))
        chunk.parts.append(data)
        chunk.size += _MESSAGE_HEAD.size + len(data)
        chunk.count += 1
        chunk.start, chunk.end = min(chunk.start, log_time), max(chunk.end, log_time)
        topic.count += 1
        self.message_count += 1
        if chunk.size >= self.chunk_size:
            self._finish_chunk()

    def write_rows(self, channel_ids: Sequence[int], columns: Sequence[Any],
                   log_times: np.ndarray, after: Sequence[tuple[int, int, bytes]] = ()) -> None:
        """Append ``len(log_times)`` rows, each one message per channel in ``channel_ids`` at
        that row's log time (publish time = log time), in row order: input and outputs of one
        instant stay together, which is the order ``ros2 bag play`` needs.

        Each column is a list of payload bytes or a 2-D uint8 array (one fixed-size payload a
        row). ``after`` holds (row, channel id, payload) messages of lower-rate topics, each
        written right after that row with the row's log time.
        """
        log_times = np.asarray(log_times, dtype=np.int64)
        rows = len(log_times)
        if not rows:
            return
        if len(columns) != len(channel_ids):
            raise ValueError('one column per channel id')
        for c, column in enumerate(columns):
            if len(column) != rows:
                raise ValueError(f'column {c} has {len(column)} payloads for {rows} rows')
        inserts = sorted(after, key=lambda item: item[0])
        if inserts and not 0 <= inserts[0][0] <= inserts[-1][0] < rows:
            raise ValueError(f'an insert row is outside 0..{rows - 1}')
        block = _Block(_Framed(channel_ids, [_uniform(c) for c in columns], log_times),
                       inserts)
        for channel_id in channel_ids:
            self._by_channel[channel_id].count += rows
        for _, channel_id, _ in inserts:
            self._by_channel[channel_id].count += 1
        self.message_count += len(block.positions)
        self._append_block(block)

    def _append_block(self, block: _Block) -> None:
        """Cut the block's records into the open chunk and the next ones: a chunk ends after
        the first row or insert that brings it to ``chunk_size`` (as ``write`` cuts)."""
        at = 0
        while at < block.size:
            room = self.chunk_size - self._chunk.size
            cut = int(np.searchsorted(block.unit_end, at + room, 'left'))
            stop = int(block.unit_end[cut]) if cut < len(block.unit_end) else block.size
            self._append_records(block, at, stop)
            at = stop
            if self._chunk.size >= self.chunk_size:
                self._finish_chunk()

    def _append_records(self, block: _Block, start: int, stop: int) -> None:
        chunk = self._chunk
        first, last = np.searchsorted(block.positions, (start, stop), 'left')
        channels = block.channels[first:last]
        times = block.log_times[first:last]
        offsets = block.positions[first:last] - start + chunk.size
        for channel_id in np.unique(channels).tolist():
            mine = channels == channel_id
            chunk.row_times[channel_id].append(times[mine])
            chunk.row_offsets[channel_id].append(offsets[mine])
        chunk.parts.append(block.data[start:stop])
        chunk.size += stop - start
        chunk.count += last - first
        chunk.start = min(chunk.start, int(times.min()))
        chunk.end = max(chunk.end, int(times.max()))

    def encode(self, type_name: str, message: Any) -> bytes:
        """CDR bytes of a message given as a dict or object (mcap_ros2's dynamic encoder), for
        writing without rclpy; tens of microseconds a message, so for low-rate topics."""
        type_name = full_type_name(type_name)
        encoder = self._encoders.get(type_name)
        if encoder is None:
            from mcap_ros2._dynamic import serialize_dynamic
            text = self._texts.get(type_name) or self._definitions.get(type_name).text
            encoder = self._encoders[type_name] = serialize_dynamic(type_name, text)[type_name]
        return encoder(message)

    def flush(self) -> None:
        """Finish the open chunk now, so a crash after this loses nothing written before."""
        self._finish_chunk()
        self._written()

    def close(self) -> None:
        """Finalise: last chunk, metadata record, summary, footer. Idempotent."""
        if self.closed:
            return
        self.closed = True
        finalised = False
        try:
            self._finish_chunk()
            self._write_metadata()
            self._write_summary()
            finalised = True
        finally:
            self._stop_thread()
            self._file.close(finalised)

    def abandon(self) -> None:
        """Close the file without finalising it (after a write error it cannot be)."""
        self.closed = True
        self._stop_thread()
        self._file.close(finalised=False)

    def _stop_thread(self) -> None:
        if self._thread is not None:
            self._thread.stop()

    def __enter__(self) -> Ros2McapWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _emit(self, record: Any) -> None:
        self._written()                     # after the chunks before it
        self._file.write(_records(record))

    def _finish_chunk(self) -> None:
        chunk = self._chunk
        if not chunk.count:
            return
        indexes = [(channel_id, _message_index(channel_id, *chunk.index(channel_id)))
                   for channel_id in sorted(set(chunk.times) | set(chunk.row_times))]
        if self._thread is None:
            self._write_chunk((chunk, indexes))
            self._chunk = _Chunk()          # only now: after a failed write it is still there
        else:
            self._chunk = _Chunk()
            self._thread.submit((chunk, indexes))

    def _write_chunk(self, job: tuple[_Chunk, list[tuple[int, bytes]]]) -> None:
        """Compress, frame and write one chunk with its message indexes; note its index.

        The indexes come ready-made: on the background thread every numpy call would give
        up the GIL and wait to get it back from a producer running Python.
        """
        chunk, indexes = job
        data = b''.join(chunk.parts)
        compressed = self._compress(data)
        start = self._file.position
        parts = [_records(Chunk(compression='' if self.compression == 'none'
                                else self.compression, data=compressed,
                                message_start_time=chunk.start, message_end_time=chunk.end,
                                uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data)))]
        chunk_length = len(parts[0])
        index_offsets = {}
        for channel_id, index in indexes:
            index_offsets[channel_id] = start + sum(map(len, parts))
            parts.append(index)
        block = b''.join(parts)
        self._file.write(block)             # one write: a chunk with its indexes, or nothing
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=chunk.start, message_end_time=chunk.end,
            chunk_start_offset=start, chunk_length=chunk_length,
            message_index_offsets=index_offsets,
            message_index_length=len(block) - chunk_length,
            compression=self.compression if self.compression != 'none' else '',
            compressed_size=len(compressed), uncompressed_size=len(data)))
        self._start, self._end = min(self._start, chunk.start), max(self._end, chunk.end)

    def _written(self) -> None:
        """Wait for the chunks handed to the background thread (their failure raises)."""
        if self._thread is not None:
            self._thread.drain()

    def open_chunk_counts(self) -> dict[int, int]:
        """Messages per channel id in the chunk not yet handed to the kernel (lost if the
        disk fails before it is)."""
        self._written()
        chunk = self._chunk
        return {channel: len(chunk.times[channel]) + sum(len(t) for t in chunk.row_times[channel])
                for channel in set(chunk.times) | set(chunk.row_times)}

    def _write_metadata(self) -> None:
        record = Metadata(name='rosbag2', metadata={
            'serialized_metadata': self._serialized_metadata(),
            'ROS_DISTRO': os.environ.get('ROS_DISTRO', 'jazzy')})
        self._written()
        offset = self._file.position
        self._emit(record)
        self._metadata_indexes.append(MetadataIndex(
            offset=offset, length=self._file.position - offset, name='rosbag2'))

    def _write_summary(self) -> None:
        """DataEnd, then the summary section in mcap-python's layout, footer and magic."""
        self._emit(DataEnd(data_section_crc=0))
        summary_start = self._file.position
        builder, offsets = RecordBuilder(), []
        groups = [(Opcode.SCHEMA, list(self._schemas.values())),
                  (Opcode.CHANNEL, self._channels),
                  (Opcode.STATISTICS, [self._statistics()]),
                  (Opcode.CHUNK_INDEX, self._chunk_indexes),
                  (Opcode.METADATA_INDEX, self._metadata_indexes)]
        for opcode, records in groups:
            group_start = builder.count
            for record in records:
                record.write(builder)
            if records:
                offsets.append(SummaryOffset(group_opcode=opcode,
                                             group_start=summary_start + group_start,
                                             group_length=builder.count - group_start))
        offset_start = summary_start + builder.count
        for offset in offsets:
            offset.write(builder)
        summary = builder.end()
        crc = zlib.crc32(struct.pack('<BQQQ', Opcode.FOOTER, 20, summary_start, offset_start),
                         zlib.crc32(summary))
        self._file.write(summary)
        self._emit(Footer(summary_start=summary_start, summary_offset_start=offset_start,
                          summary_crc=crc))
        self._file.write(MAGIC)

    def _statistics(self) -> Statistics:
        return Statistics(
            message_count=self.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._start if self.message_count else 0,
            message_end_time=self._end,
            channel_message_counts={t.channel_id: t.count for t in self._topics.values()})

    def _serialized_metadata(self) -> str:
        """What rosbag2 writes as metadata.yaml (without the top-level key), version 9."""
        start, end = self.time_range
        return dump(bag_metadata(self._topics.values(),
                                 [FileEntry(self.path.name, start, end, self.message_count)],
                                 self.custom_data))


class _Framed:
    """Message records of a block of rows, one per channel a row, as one buffer.

    When every column is fixed-size (the usual case: one frame_id per topic) all records are
    one numpy table and the buffer is its memory; otherwise each row is a header and payload
    per column, joined.
    """

    def __init__(self, channel_ids: Sequence[int], columns: list, log_times: np.ndarray):
        rows = len(log_times)
        self.log_times = log_times
        self.channel_ids = np.asarray(channel_ids, np.int64)
        if all(isinstance(c, np.ndarray) for c in columns):
            fields = []
            for c, column in enumerate(columns):
                if column.ndim != 2 or column.dtype != np.uint8:
                    raise ValueError('an array column must be 2-D uint8 (one payload a row)')
                fields += [(f'{name}{c}', kind) for name, kind in _HEAD_DTYPE.descr]
                fields.append((f'payload{c}', 'u1', (column.shape[1],)))
            table = np.empty(rows, np.dtype(fields))
            for c, (channel_id, column) in enumerate(zip(channel_ids, columns)):
                _fill_heads(table, str(c), channel_id, column.shape[1], log_times)
                table[f'payload{c}'] = column
            self.data = memoryview(table.view(np.uint8))
            sizes = np.array([_HEAD_DTYPE.itemsize + c.shape[1] for c in columns], np.int64)
            starts = np.cumsum(sizes) - sizes
            self.offsets = np.arange(rows, dtype=np.int64)[:, None] * table.itemsize + starts
            self.row_end = (np.arange(rows, dtype=np.int64) + 1) * table.itemsize
        else:
            sizes, pieces = [], []
            for channel_id, column in zip(channel_ids, columns):
                lengths = (np.full(rows, column.shape[1], np.int64)
                           if isinstance(column, np.ndarray)
                           else np.fromiter(map(len, column), np.int64, rows))
                heads = np.empty(rows, _HEAD_DTYPE)
                _fill_heads(heads, '', channel_id, lengths, log_times)
                raw, size = heads.tobytes(), _HEAD_DTYPE.itemsize
                pieces += [[raw[i:i + size] for i in range(0, rows * size, size)],
                           [bytes(row) for row in column] if isinstance(column, np.ndarray)
                           else list(column)]
                sizes.append(size + lengths)
            parts: list[bytes] = [b''] * (rows * len(pieces))
            for slot, piece in enumerate(pieces):
                parts[slot::len(pieces)] = piece
            self.data = memoryview(b''.join(parts))
            sizes = np.stack(sizes, axis=1)
            self.offsets = np.cumsum(sizes.ravel()).reshape(sizes.shape) - sizes
            self.row_end = self.offsets[:, -1] + sizes[:, -1]


class _Block:
    """A block of rows with the lower-rate messages inserted after their rows, as one buffer
    of records in file order, with each message's position, channel and log time (sorted by
    position) and where each row or insert ends (where a chunk may be cut)."""

    def __init__(self, framed: _Framed, inserts: list[tuple[int, int, bytes]]) -> None:
        rows, columns = framed.offsets.shape
        after = np.array([row for row, _, _ in inserts], np.int64)
        sizes = np.array([_MESSAGE_HEAD.size + len(p) for _, _, p in inserts], np.int64)
        ahead = np.concatenate(([0], np.cumsum(sizes)))      # insert bytes before each insert
        shift = ahead[np.searchsorted(after, np.arange(rows), 'left')]   # ... before each row
        inserted = framed.row_end[after] + ahead[:-1]
        times = framed.log_times
        # Insert j follows row after[j] and the inserts before it: its place among the units
        # (rows, inserts) and among the messages is known without sorting.
        order = np.arange(len(inserts))
        self.unit_end = _merged(framed.row_end + shift, inserted + sizes, after + 1 + order)
        self.size = int(self.unit_end[-1])
        slots = (after + 1) * columns + order
        self.positions = _merged((framed.offsets + shift[:, None]).ravel(), inserted, slots)
        self.channels = _merged(np.tile(framed.channel_ids, rows), np.array(
            [channel for _, channel, _ in inserts], np.int64), slots)
        self.log_times = _merged(np.repeat(times, columns), times[after], slots)
        if not inserts:
            self.data = framed.data
            return
        parts, taken = [], 0
        for (row, channel_id, payload), end in zip(inserts, framed.row_end[after].tolist()):
            if end > taken:
                parts.append(framed.data[taken:end])
                taken = end
            time = int(times[row])
            parts += [_MESSAGE_HEAD.pack(Opcode.MESSAGE, 22 + len(payload), channel_id, 0,
                                         time, time), payload]
        parts.append(framed.data[taken:])
        self.data = memoryview(b''.join(parts))


def _merged(base: np.ndarray, extra: np.ndarray, slots: np.ndarray) -> np.ndarray:
    """``base`` with the values of ``extra`` placed at ``slots`` of the result."""
    out = np.empty(len(base) + len(extra), base.dtype)
    taken = np.zeros(len(out), bool)
    taken[slots] = True
    out[slots] = extra
    out[~taken] = base
    return out


def _fill_heads(table: np.ndarray, suffix: str, channel_id: int, lengths, log_times) -> None:
    table[f'opcode{suffix}'] = Opcode.MESSAGE
    table[f'length{suffix}'] = 22 + np.asarray(lengths)
    table[f'channel{suffix}'] = channel_id
    table[f'sequence{suffix}'] = 0
    table[f'log_time{suffix}'] = log_times
    table[f'publish_time{suffix}'] = log_times


def _uniform(column: Any) -> Any:
    """A list of equal-length payloads as a 2-D uint8 array (the fast path), else unchanged."""
    if isinstance(column, np.ndarray) or not column:
        return column
    size = len(column[0])
    if size and all(len(p) == size for p in column):
        return np.frombuffer(b''.join(column), np.uint8).reshape(len(column), size)
    return column


def _message_index(channel_id: int, t: np.ndarray, o: np.ndarray) -> bytes:
    """One MessageIndex record, entries sorted by log time, then by offset."""
    order = np.lexsort((o, t))
    entries = np.empty((len(t), 2), '<u8')
    entries[:, 0], entries[:, 1] = t[order], o[order]
    body = entries.tobytes()
    return _INDEX_HEAD.pack(Opcode.MESSAGE_INDEX, 6 + len(body), channel_id, len(body)) + body


def _compressor(name: str):
    if name == 'zstd':
        import zstandard
        return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress
    if name == 'lz4':
        import lz4.frame
        return lz4.frame.compress
    return lambda data: data


def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic
