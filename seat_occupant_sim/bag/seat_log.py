"""Seat motion from a logged drive: any rosbag2 log (MCAP or sqlite3 file, bag directory, split
files as one log, compressed or not), a ROS 1 bag or a CSV (see log_files) with sensor_msgs/Imu,
geometry_msgs/AccelStamped or geometry_msgs/AccelWithCovarianceStamped, streamed in blocks,
damaged logs read as far as they go.

Reading only, as rosbags reads: every decodable message comes out as it was logged (stamp,
log time, the raw linear acceleration, optionally its bytes), in log order. What a sample
means (which axis is up, gravity) and whether it could be real (non-finite, absurd,
repeated or backwards stamps) is the engine's rule (seat_motion: SeatFrame, SampleCleaner),
the same for every source. Irregularities of the log itself are counted and described in
``problems`` rather than raised, because a damaged log is still worth replaying:
undecodable messages are skipped, damaged chunks too, gaps are reported. Only a log with
nothing to replay (missing topic, unsupported type, unreadable file) raises SeatMotionError.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap.records import Channel, Schema

from seat_occupant_sim import contract
from seat_occupant_sim.bag.log_files import CSV, LogPathError, resolve_log
from seat_occupant_sim.bag.log_reader import LogBatch, LogReader, LogTopic
from seat_occupant_sim.bag.scan import gather
from seat_occupant_sim.bag.seat_cdr import SEAT_TYPES, decode_seat, undecodable_reason
from seat_occupant_sim.stamp_gaps import StampGaps

PREFERRED_TOPICS = (contract.in_log(contract.INPUT_TOPIC),
                    contract.in_log(contract.SEAT_INPUT_TOPIC))
_EXAMPLES = 3                         # irregularities described one by one before only counting


UNREADABLE, NO_SEAT_TOPIC, NO_SAMPLES = 'unreadable', 'no_seat_topic', 'no_samples'


class SeatMotionError(ValueError):
    """The log holds no seat motion that can be replayed; the message says why, ``kind``
    which of UNREADABLE (no log there, or one that cannot be read), NO_SEAT_TOPIC,
    NO_SAMPLES."""

    def __init__(self, message: str, kind: str = NO_SEAT_TOPIC) -> None:
        super().__init__(message)
        self.kind = kind


@dataclass
class SeatBlock:
    """Consecutive decodable samples as logged: stamps, log times, the raw linear acceleration
    (N x 3, sensor axes, gravity included), when asked for each message's CDR bytes (to
    copy the input into another file: a list of bytes, or one N x size uint8 array where all
    have one size, the usual case, which a writer frames without a copy a message), and the
    angular vector (N x 3, sensor axes: what
    ``SeatMotionLog.angular_kind`` says, None if the log carries none)."""

    t_ns: np.ndarray
    log_time_ns: np.ndarray
    xyz: np.ndarray
    payloads: list[bytes] | np.ndarray | None = None
    angular: np.ndarray | None = None

    def tail(self, count: int) -> SeatBlock:
        """The block without its first ``count`` samples."""
        return SeatBlock(self.t_ns[count:], self.log_time_ns[count:], self.xyz[count:],
                         self.payloads[count:] if self.payloads is not None else None,
                         self.angular[count:] if self.angular is not None else None)


@dataclass
class SeatLogStats:
    """Counts of what the last pass read, accepted and dropped."""

    messages: int = 0
    samples: int = 0
    undecodable: int = 0
    gaps: int = 0
    largest_gap_s: float = 0.0
    nominal_period_s: float | None = None
    first_t_ns: int | None = None
    last_t_ns: int | None = None      # the newest stamp
    examples: dict[str, list[str]] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        if self.first_t_ns is None or self.last_t_ns is None:
            return 0.0
        return (self.last_t_ns - self.first_t_ns) * 1e-9


class SeatMotionLog:
    """Iterate ``(t_ns, xyz)`` blocks of the seat motion in a log (see read_seat_motion).

    Each iteration reads the log again and refreshes ``problems``, ``stats`` and
    ``finalised``.
    """

    def __init__(self, path: str | Path, topic: str | None = None, *,
                 time_source: str = 'header', block_size: int = 8192, csv=None) -> None:
        self.path = Path(path)
        if time_source not in ('header', 'log'):
            raise ValueError(f"time_source must be 'header' or 'log', got {time_source!r}")
        if block_size < 1:
            raise ValueError('block_size must be positive')
        self.time_source, self.block_size = time_source, block_size
        self.requested = _absolute(topic) if topic else None
        self._pass: tuple[LogReader, _Samples] | None = None
        self.stats = SeatLogStats()
        self.topic: str | None = None
        self.type_name: str | None = None
        self.channel: Channel | None = None       # the chosen channel (metadata: QoS, hash)
        self.schema: Schema | None = None
        self.finalised = False
        self._note: str | None = None
        try:
            self.files = resolve_log(self.path, csv)
            self._summary = LogReader(self.files).topics_up_front()
        except LogPathError as err:
            raise SeatMotionError(str(err), UNREADABLE) from None
        if self.files.storage == CSV:
            self.time_source = 'log'           # the CSV's time is the stamp and the log time
        if self._summary is not None:
            self._choose(self._summary, final=True)

    def __iter__(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        for block in self.blocks():
            yield block.t_ns, block.xyz

    def blocks(self, keep_payloads: bool = False) -> Iterator[SeatBlock]:
        """Decodable samples in blocks of ``block_size`` (the last may be shorter); raises
        SeatMotionError at the end if the log held no replayable seat motion."""
        self.stats = SeatLogStats()
        reader = LogReader(self.files)
        seen: list[LogTopic] = []

        def on_topic(topic: LogTopic) -> bool:
            seen.append(topic)
            if self.topic is None:
                self._choose(seen, final=False)
            return (topic.name, topic.type_name) == (self.topic, self.type_name)

        reader.on_topic = on_topic
        samples = _Samples(self, keep_payloads)
        self._pass = (reader, samples)
        for batch in reader.batches():
            yield from samples.add(batch)
        yield from samples.flush()
        self.finalised = reader.finalised
        if self._summary is None:
            try:
                self._choose(seen, final=True)    # raises naming the topics that were found
            except SeatMotionError as err:
                kind = UNREADABLE if reader.problems and not seen else err.kind   # nothing read
                raise SeatMotionError('; '.join([str(err)] + reader.problems), kind) from None
        if self.stats.samples == 0:
            raise SeatMotionError(f'{self.path}: topic {self.topic} holds no usable samples'
                                  + (': ' + '; '.join(self.problems) if self.problems else ''),
                                  NO_SAMPLES)

    @property
    def horizontal(self) -> bool:
        """Whether the readings hold the horizontal axes (not so a one-column CSV: its seat_x
        and seat_y would be zeros by construction, not measured)."""
        return self.files.csv is None or len(self.files.csv.columns) == 3

    @property
    def angular(self) -> bool:
        """Whether the readings hold angular motion (not so a CSV: its angular part is zeros
        by construction, not measured)."""
        return self.files.csv is None

    @property
    def problems(self) -> list[str]:
        """What was wrong in the current or last pass, one sentence each, as it reads."""
        if self._pass is None:
            return []
        reader, samples = self._pass
        return reader.problems + samples.describe()

    def _choose(self, topics: list[LogTopic], final: bool) -> LogTopic | None:
        """Pick the seat topic; when ``final``, raise SeatMotionError naming what exists."""
        def usable(topic: LogTopic) -> bool:
            return topic.type_name in SEAT_TYPES and topic.encoding == 'cdr'

        listing = ', '.join(f'{t.name} ({t.type_name or "(no schema)"})' for t in topics) \
            or 'none'
        wanted_types = ', '.join(SEAT_TYPES[:-1]) + ' or ' + SEAT_TYPES[-1]
        if self.requested:
            match = [t for t in topics if t.name == self.requested]
            if not match:
                if final:
                    raise SeatMotionError(f'{self.path}: no topic {self.requested}; topics in '
                                          f'the log: {listing}')
                return None
            chosen = next((t for t in match if usable(t)), None)
            if chosen is None:
                if final:
                    raise SeatMotionError(
                        f'{self.path}: topic {self.requested} is '
                        f'{match[0].type_name or "(no schema)"} ({match[0].encoding}); seat '
                        f'motion must be CDR {wanted_types}')
                return None
            return self._take(chosen)
        candidates = [t for t in topics if usable(t)]
        if not candidates:
            if final:
                raise SeatMotionError(f'{self.path}: no {wanted_types} topic; topics in the '
                                      f'log: {listing}')
            return None
        if self.topic is None:
            candidates.sort(key=lambda t: (PREFERRED_TOPICS.index(t.name) if t.name in
                                           PREFERRED_TOPICS else len(PREFERRED_TOPICS)))
        else:                       # already streaming one: keep it, only note the others
            candidates.sort(key=lambda t: (t.name, t.type_name) != (self.topic, self.type_name))
        if len(candidates) > 1 and final:
            others = ', '.join(t.name for t in candidates[1:])
            self._note = (f'several seat-motion topics: replayed {candidates[0].name} '
                          f'(also {others}; choose with --topic)')
        return self._take(candidates[0])

    def _take(self, topic: LogTopic) -> LogTopic:
        if self.topic is None or self.channel is None:
            self.channel, self.schema = topic.channel, topic.schema
        self.topic, self.type_name = topic.name, topic.type_name
        return topic


class _Samples:
    """Decodes one channel's messages and re-blocks them (vectorised per chunk)."""

    def __init__(self, log: SeatMotionLog, keep_payloads: bool) -> None:
        self.log, self.stats = log, log.stats
        self.keep_payloads = keep_payloads
        self.use_log_time: bool | None = None if log.time_source == 'header' else True
        self.newest = np.iinfo(np.int64).min
        self.gaps = StampGaps()
        self.notes: list[str] = []
        self.pending: list[SeatBlock] = []
        self.pending_count = 0

    def add(self, batch: LogBatch) -> Iterator[SeatBlock]:
        log, stats, table = self.log, self.stats, batch.table
        stamp, xyz, angular, ok = decode_seat(batch.buffer, table.payload_start,
                                              table.payload_size, log.type_name)
        stats.messages += len(ok)
        self._undecodable(batch, table, ok)
        if self.use_log_time is None and ok.any():
            self.use_log_time = bool(stamp[np.argmax(ok)] == 0)
            if self.use_log_time:
                self.notes.append('header stamps are zero: used the log (receive) times')
        rows = np.flatnonzero(ok)
        if not len(rows):
            return
        times = (table.log_time if self.use_log_time else stamp)[rows]
        first_block = stats.first_t_ns is None
        if first_block:
            stats.first_t_ns = int(times[0])
        self._gaps(times)
        self.newest = max(self.newest, int(times.max()))
        stats.last_t_ns = self.newest
        stats.samples += len(rows)
        payloads = None
        if self.keep_payloads:
            payloads = _payloads(batch.buffer, table.payload_start[rows],
                                 table.payload_size[rows])
        self.pending.append(SeatBlock(times, table.log_time[rows], xyz[rows], payloads,
                                      angular[rows]))
        self.pending_count += len(rows)
        while self.pending_count >= log.block_size:
            yield self._take(log.block_size)

    def flush(self) -> Iterator[SeatBlock]:
        if self.pending_count:
            yield self._take(self.pending_count)

    def _take(self, count: int) -> SeatBlock:
        """The first ``count`` pending samples as one block."""
        blocks = self.pending
        payloads = join_payloads([b.payloads for b in blocks]) if self.keep_payloads else None
        whole = SeatBlock(np.concatenate([b.t_ns for b in blocks]),
                          np.concatenate([b.log_time_ns for b in blocks]),
                          np.concatenate([b.xyz for b in blocks]), payloads,
                          np.concatenate([b.angular for b in blocks]))
        rest = len(whole.t_ns) - count
        self.pending = [whole.tail(count)] if rest else []
        self.pending_count = rest
        return SeatBlock(whole.t_ns[:count], whole.log_time_ns[:count], whole.xyz[:count],
                         payloads[:count] if payloads is not None else None,
                         whole.angular[:count])

    def _gaps(self, times: np.ndarray) -> None:
        """Gaps by the one rule of stamp_gaps (the live node's too), listed with examples."""
        stats, gaps = self.stats, self.gaps
        gap, intervals = gaps.update(times)
        stats.nominal_period_s, stats.largest_gap_s = gaps.nominal_period_s, gaps.largest_s
        self._count('gaps', gap, times,
                    lambda i: f'{intervals[i] * 1e-9:.4g} s before {self._at(times[i])}')

    def _undecodable(self, batch: LogBatch, table, ok: np.ndarray) -> None:
        bad = ~ok
        self._count('undecodable', bad, table.log_time, lambda i: batch.source + ': ' +
                    undecodable_reason(batch.buffer, int(table.payload_start[i]),
                                       int(table.payload_size[i])))

    def _count(self, kind: str, mask: np.ndarray, t: np.ndarray, describe) -> None:
        count = int(np.count_nonzero(mask))
        if not count:
            return
        setattr(self.stats, kind, getattr(self.stats, kind) + count)
        examples = self.stats.examples.setdefault(kind, [])
        for i in np.flatnonzero(mask)[:_EXAMPLES - len(examples)]:
            examples.append(describe(int(i)))

    def _at(self, t_ns: int) -> str:
        origin = self.stats.first_t_ns
        return f't={(int(t_ns) - (origin if origin is not None else int(t_ns))) * 1e-9:.4f} s'

    def describe(self) -> list[str]:
        """One sentence per kind of irregularity, with the first few examples."""
        stats = self.stats
        out = ([self.log._note] if self.log._note else []) + self.notes
        labels = {'undecodable': 'undecodable messages skipped',
                  'gaps': f'gaps longer than {contract.GAP_PERIODS:g} sample periods'}
        for kind, label in labels.items():
            count = getattr(stats, kind)
            if count:
                out.append(f'{count} {label} (e.g. ' + '; '.join(stats.examples[kind]) + ')')
        return out


def _payloads(buffer: bytes, start: np.ndarray, size: np.ndarray) -> list[bytes] | np.ndarray:
    """The payloads at ``start``/``size`` of ``buffer``: one array when all have one size."""
    if len(size) and (size == size[0]).all():
        return gather(np.frombuffer(buffer, np.uint8), start, 'u1', int(size[0]))
    return [buffer[s:s + n] for s, n in zip(start.tolist(), size.tolist())]


def join_payloads(parts: list[list[bytes] | np.ndarray]) -> list[bytes] | np.ndarray:
    """Blocks' payloads end to end, one array while they all have one size (the one part
    itself, not a copy, when only one has any)."""
    arrays = [p for p in parts if len(p)]
    if arrays and all(isinstance(p, np.ndarray) and p.shape[1] == arrays[0].shape[1]
                      for p in arrays):
        return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)
    return [bytes(p) for part in parts for p in part]


def read_seat_motion(path: str | Path, topic: str | None = None, **options) -> SeatMotionLog:
    """Open a log's seat motion for streaming. ``topic=None`` picks the seat-motion topic
    (/seat/imu, then /occupant/seat_input, then any seat-motion type). ``path``: an MCAP,
    .db3 or .bag file, a bag directory or its metadata.yaml (a CSV with ``csv``, a
    CsvFormat). Raises SeatMotionError at once when the path or the summary already shows
    there is nothing to replay, otherwise while iterating; ``options``: time_source
    ('header' | 'log'), block_size, csv."""
    return SeatMotionLog(path, topic, **options)


def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic
