"""Offline replay: a logged drive's seat motion through the occupant model, as fast as it runs.

The log is streamed (read_seat_motion) into the offline driver (seat_motion.simulate_samples),
so memory stays flat in the log length. Outputs, all optional but the summary:

- OUT.mcap, rosbag2-shaped: the input messages copied byte for byte (schema and QoS taken from
  the log), ``occupant/state`` for every input sample, ``occupant/acceleration_ratios`` and
  ``occupant/ride_comfort`` at the node's rates; every message in the input's log time, so
  plots of the two files line up;
- a summary: whole-log peak and RMS acceleration ratios, ISO 2631-1 figures of the seat, head
  and torso (comfort.report), and every problem met on the way.

Same log and options give the same file, byte for byte: nothing depends on the wall clock.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seat_occupant_sim.bag.definitions import MessageDefinition
from seat_occupant_sim.bag.fixed_cdr import (ACCELERATION_RATIOS_FIELDS, OCCUPANT_STATE_FIELDS,
                                             HeaderedLayout)
from seat_occupant_sim.bag.qos import parse_profiles
from seat_occupant_sim.bag.seat_log import SeatBlock, SeatMotionLog
from seat_occupant_sim.bag.writer import DEFAULT_CHUNK_SIZE, DEFAULT_COMPRESSION, Ros2McapWriter
from seat_occupant_sim.comfort.digital import minimum_sample_rate
from seat_occupant_sim.comfort.metrics import ComfortMeterBank
from seat_occupant_sim.comfort.report import ComfortReport, LocationFigures, build_report
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, ModelParams, Simulator
from seat_occupant_sim.model.running_ratios import RunningRatios
from seat_occupant_sim.seat_motion import simulate_samples

STATE_TOPIC = '/occupant/state'
RATIOS_TOPIC = '/occupant/acceleration_ratios'
COMFORT_TOPIC = '/occupant/ride_comfort'
STATE_TYPE = 'seat_occupant_msgs/msg/OccupantState'
RATIOS_TYPE = 'seat_occupant_msgs/msg/AccelerationRatios'
COMFORT_TYPE = 'seat_occupant_msgs/msg/RideComfort'
COMFORT_LOCATIONS = (('seat', None), ('head', BODY_NAMES.index('head')),
                     ('torso', BODY_NAMES.index('torso')))


@dataclass(frozen=True)
class ReplayOptions:
    """What to replay and what to write; rates and window as the node's defaults."""

    out: Path | None = None
    overwrite: bool = False
    frame_id: str = 'seat'
    ratios_window_s: float = 2.0
    ratios_rate_hz: float = 10.0
    comfort_rate_hz: float = 1.0
    weighting: str = 'Wk'
    compression: str = DEFAULT_COMPRESSION
    chunk_size: int = DEFAULT_CHUNK_SIZE

    def __post_init__(self) -> None:
        for name in ('ratios_window_s', 'ratios_rate_hz', 'comfort_rate_hz'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be positive, got {getattr(self, name)!r}')


@dataclass
class ReplaySummary:
    """What a replay did and found."""

    log: str
    topic: str
    type_name: str
    samples: int
    log_duration_s: float
    wall_s: float                   # everything, the model's start-up included
    startup_s: float                # building the Simulator (loading the compiled kernel)
    peak_ratio: dict[str, float]
    rms_ratio: dict[str, float]
    seat_peak: float
    seat_rms: float
    comfort: ComfortReport | None
    problems: list[str] = field(default_factory=list)
    out: str | None = None
    messages_written: int = 0

    @property
    def speed(self) -> float:
        """Log time replayed per wall-clock second, start-up included (x real time)."""
        return self.log_duration_s / self.wall_s if self.wall_s > 0 else math.inf

    @property
    def running_speed(self) -> float:
        """The same without the model's one-off start-up (what longer logs tend to)."""
        running = self.wall_s - self.startup_s
        return self.log_duration_s / running if running > 0 else math.inf

    def to_dict(self) -> dict:
        """JSON-ready form (NaN -> None)."""
        def clean(value):
            return None if isinstance(value, float) and not math.isfinite(value) else value
        return {
            'log': self.log, 'topic': self.topic, 'type': self.type_name,
            'samples': self.samples, 'log_duration_s': self.log_duration_s,
            'wall_s': self.wall_s, 'startup_s': self.startup_s,
            'times_real_time': clean(self.speed),
            'times_real_time_after_startup': clean(self.running_speed),
            'seat_peak_m_s2': clean(self.seat_peak), 'seat_rms_m_s2': clean(self.seat_rms),
            'peak_ratio': {k: clean(v) for k, v in self.peak_ratio.items()},
            'rms_ratio': {k: clean(v) for k, v in self.rms_ratio.items()},
            'comfort': self.comfort.to_dict() if self.comfort else None,
            'problems': self.problems, 'out': self.out,
            'messages_written': self.messages_written,
        }

    def format_text(self) -> str:
        """Human summary: ratios table, comfort table, problems."""
        lines = [f'replayed {self.topic} ({self.type_name}) of {self.log}: {self.samples} '
                 f'samples, {self.log_duration_s:.3f} s of log in {self.wall_s:.2f} s '
                 f'({self.speed:.0f}x real time; {self.running_speed:.0f}x after the '
                 f'{self.startup_s:.2f} s model start-up)',
                 f'seat: peak {self.seat_peak:.4g} m/s^2, rms {self.seat_rms:.4g} m/s^2',
                 f'{"body":<10}{"peak AR":>10}{"rms AR":>10}   (whole log, absolute '
                 'acceleration over the seat\'s)']
        for name in BODY_NAMES:
            lines.append(f'{name:<10}{self.peak_ratio[name]:>10.4f}{self.rms_ratio[name]:>10.4f}')
        if self.comfort is not None:
            lines.append(self.comfort.format_text())
        if self.out:
            lines.append(f'wrote {self.messages_written} messages to {self.out}')
        lines.extend(f'problem: {p}' for p in self.problems)
        return '\n'.join(lines)


class _Stop(Exception):
    """The model blew up: the rest of the log cannot be answered."""


class _WholeLogRatios:
    """Peak and RMS of seat and bodies over everything replayed."""

    def __init__(self) -> None:
        self.peak = np.zeros(7)
        self.sum2 = np.zeros(7)
        self.count = 0

    def update(self, seat: np.ndarray, body: np.ndarray) -> None:
        values = np.column_stack((seat, body))
        np.maximum(self.peak, np.abs(values).max(axis=0), out=self.peak)
        self.sum2 += np.einsum('ij,ij->j', values, values)
        self.count += len(seat)

    def ratios(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        rms = np.sqrt(self.sum2 / max(self.count, 1))
        with np.errstate(divide='ignore', invalid='ignore'):
            return (self.peak[1:] / self.peak[0], rms[1:] / rms[0], float(self.peak[0]),
                    float(rms[0]))


class _Cadence:
    """Splits sample stamps into periods; a period ends before the first row of the next."""

    def __init__(self, period_s: float) -> None:
        self.period_ns = int(round(1e9 / period_s)) if period_s > 0 else 0
        self.origin: int | None = None
        self.last_group: int | None = None

    def starts(self, t_ns: np.ndarray) -> np.ndarray:
        """Rows of ``t_ns`` that start a new period (a message is due just before them)."""
        if self.origin is None:
            self.origin = int(t_ns[0])
        group = (t_ns - self.origin) // self.period_ns
        previous = np.concatenate(([group[0] if self.last_group is None else self.last_group],
                                   group[:-1]))
        self.last_group = int(group[-1])
        return np.flatnonzero(group != previous)


class _Outputs:
    """The OUT file: topics, fast state rows, ratio and comfort messages in log-time order."""

    def __init__(self, options: ReplayOptions, log: SeatMotionLog) -> None:
        self.writer = Ros2McapWriter(options.out, chunk_size=options.chunk_size,
                                     compression=options.compression,
                                     overwrite=options.overwrite)
        metadata = log.channel.metadata if log.channel else {}
        definition = None
        if log.schema is not None and log.schema.encoding == 'ros2msg':
            definition = MessageDefinition(log.type_name, log.schema.data.decode(),
                                           metadata.get('topic_type_hash', ''))
        self.input_id = self.writer.add_topic(
            log.topic, log.type_name, definition=definition,
            qos_profiles=parse_profiles(metadata.get('offered_qos_profiles', '')))
        self.state_id = self.writer.add_topic(STATE_TOPIC, STATE_TYPE)
        self.ratios_id = self.writer.add_topic(RATIOS_TOPIC, RATIOS_TYPE)
        self.comfort_id = self.writer.add_topic(COMFORT_TOPIC, COMFORT_TYPE)
        self.layout = HeaderedLayout(options.frame_id, OCCUPANT_STATE_FIELDS)
        self.ratios_layout = HeaderedLayout(options.frame_id, ACCELERATION_RATIOS_FIELDS)
        self.frame_id = options.frame_id


def run_replay(path: str | Path, params: ModelParams, integration: IntegrationParams, *,
               topic: str | None = None, axis: str = 'z', remove_gravity: bool = True,
               time_source: str = 'header', options: ReplayOptions = ReplayOptions(),
               progress: Callable[[float], None] | None = None) -> ReplaySummary:
    """Replay the seat motion of the log at ``path``; ``progress`` gets log seconds done.

    Raises SeatMotionError when the log has no usable seat motion, FileExistsError when OUT
    exists (and ``overwrite`` is off) and ValueError when OUT would be the log itself.
    """
    log = SeatMotionLog(path, topic, axis, remove_gravity, time_source=time_source)
    if options.out is not None and _same_file(options.out, log.path):
        raise ValueError(f'{options.out} is the log being replayed: refusing to write over it')
    started = time.perf_counter()
    sim = Simulator(params, integration)             # loads the compiled kernel: ~1 s, once
    sim.set_seat_frequency(None)                     # a recorded ride: the parameter heart rate
    startup_s = time.perf_counter() - started
    replay = _Replay(log, sim, options, progress)
    try:
        replay.run()
    finally:
        if replay.outputs is not None:
            replay.outputs.writer.close()
    return replay.summary(time.perf_counter() - started, startup_s)


class _Replay:
    """One pass: feeds the driver, pairs its answers with the input rows, writes and meters."""

    def __init__(self, log: SeatMotionLog, sim: Simulator, options: ReplayOptions,
                 progress: Callable[[float], None] | None) -> None:
        self.log, self.sim, self.options, self.progress = log, sim, options, progress
        self.outputs: _Outputs | None = None
        self.pending: list[SeatBlock] = []
        self.whole = _WholeLogRatios()
        self.ratios = RunningRatios(options.ratios_window_s)
        self.ratio_cadence = _Cadence(options.ratios_rate_hz)
        self.comfort_cadence = _Cadence(options.comfort_rate_hz)
        self.meters: ComfortMeterBank | None = None
        self.comfort_off: str | None = None          # why comfort cannot be rated, if so
        self.driver_problems: list[str] = []
        self.unanswered = 0
        self.samples = 0
        self.origin: int | None = None
        self.last_row: tuple[int, int] | None = None     # (state stamp, log time) of last row

    def run(self) -> None:
        run = simulate_samples(self.sim, self._feed())
        try:
            for response in run:
                self._answer(response)
        except _Stop:
            pass
        self.driver_problems = list(run.problems) + self.driver_problems
        if self.last_row is not None:
            self._flush_periodic()

    def _feed(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Blocks for the driver; their log times and payloads wait in ``pending``."""
        keep = self.options.out is not None
        for block in self.log.blocks(keep_payloads=keep):
            if keep and self.outputs is None:
                self.outputs = _Outputs(self.options, self.log)
            self.pending.append(block)
            yield block.t_ns, block.accel

    def _rows(self, t_ns: np.ndarray) -> tuple[np.ndarray, list[bytes] | None, np.ndarray]:
        """Log times and payloads of the pending input rows with these stamps (FIFO)."""
        pending = self.pending
        stamps = np.concatenate([b.t_ns for b in pending])
        found = np.searchsorted(stamps, t_ns)
        matched = (found < len(stamps)) & (stamps[np.minimum(found, len(stamps) - 1)] == t_ns)
        found = found[matched]
        used = int(found[-1]) + 1 if len(found) else 0
        self.unanswered += used - len(found)           # rows the driver's gate rejected
        log_times = np.concatenate([b.log_time_ns for b in pending])[found]
        payloads = None
        if pending[0].payloads is not None:
            every = [p for b in pending for p in b.payloads]
            payloads = [every[i] for i in found.tolist()]
        self._drop_pending(used)
        return log_times, payloads, matched

    def _drop_pending(self, count: int) -> None:
        while self.pending and count >= len(self.pending[0].t_ns):
            count -= len(self.pending.pop(0).t_ns)
        if self.pending and count:
            self.pending[0] = self.pending[0].tail(count)

    def _answer(self, r) -> None:
        log_times, payloads, matched = self._rows(r.t_ns)
        if not matched.all():
            r = dataclasses.replace(r, **{f.name: getattr(r, f.name)[matched]
                                          for f in dataclasses.fields(r)})
        if not len(r.t_ns):
            return
        if not (np.isfinite(r.acceleration).all() and np.isfinite(r.seat_acceleration).all()):
            self.driver_problems.append('the model output became non-finite; replay stopped '
                                        'there')
            raise _Stop
        if self.origin is None:
            self.origin = int(r.state_t_ns[0])
        self.samples += len(r.t_ns)
        self.whole.update(r.sample_acceleration, r.acceleration)
        inserts = self._periodic(r, log_times)
        self.last_row = (int(r.state_t_ns[-1]), int(log_times[-1]))
        if self.outputs is not None:
            out = self.outputs
            state = out.layout.encode(
                r.state_t_ns, sim_time=(r.state_t_ns - self.origin) * 1e-9,
                seat_displacement=r.seat_displacement, seat_velocity=r.seat_velocity,
                seat_acceleration=r.seat_acceleration, displacement=r.displacement,
                velocity=r.velocity, acceleration=r.acceleration,
                relative_displacement=r.relative_displacement)
            out.writer.write_rows([out.input_id, out.state_id], [payloads, state], log_times,
                                  after=inserts)
        if self.progress is not None:
            self.progress((int(r.t_ns[-1]) - int(self.log.stats.first_t_ns or r.t_ns[0])) * 1e-9)

    def _periodic(self, r, log_times: np.ndarray) -> list[tuple[int, int, bytes]]:
        """Update ratios and comfort meters; messages due, as (after row, channel, payload)."""
        if self.meters is None and self.comfort_off is None:
            period = self.log.stats.nominal_period_s
            if period is None:
                period = float(np.median(np.diff(r.t_ns))) * 1e-9 if len(r.t_ns) > 1 else 1e-3
            needed = minimum_sample_rate(self.options.weighting)
            if 1.0 / period < needed:
                self.comfort_off = (f'ride comfort not computed: the seat is sampled at '
                                    f'{1.0 / period:.6g} Hz, below the {needed:g} Hz that '
                                    f'{self.options.weighting} needs (ratios are unaffected)')
            else:
                self.meters = ComfortMeterBank(self.options.weighting, 1.0 / period,
                                               len(COMFORT_LOCATIONS))
        comfort = np.column_stack([r.sample_acceleration if body is None
                                   else r.acceleration[:, body]
                                   for _, body in COMFORT_LOCATIONS])
        inserts: list[tuple[int, int, bytes]] = []
        for kind, cadence in (('ratios', self.ratio_cadence), ('comfort', self.comfort_cadence)):
            lo = 0
            for row in cadence.starts(r.t_ns).tolist() + [len(r.t_ns)]:
                if row > lo:
                    if kind == 'ratios':
                        self.ratios.update((int(r.state_t_ns[row - 1]) - self.origin) * 1e-9,
                                           r.sample_acceleration[lo:row], r.acceleration[lo:row])
                    elif self.meters is not None:
                        self.meters.update(comfort[lo:row])
                    lo = row
                if row < len(r.t_ns):
                    stamp = int(r.state_t_ns[row - 1]) if row else self.last_row[0]
                    inserts += [(row - 1, channel, payload)
                                for channel, payload in self._messages(kind, stamp)]
        before = [i for i in inserts if i[0] < 0]           # due before this batch's first row
        for _, channel, payload in before:
            self.outputs.writer.write(channel, payload, self.last_row[1])
        return [i for i in inserts if i[0] >= 0]

    def _messages(self, kind: str, stamp_ns: int) -> list[tuple[int, bytes]]:
        """The ratio message or the comfort messages (one per location) at ``stamp_ns``."""
        out = self.outputs
        if out is None or (kind == 'comfort' and self.meters is None):
            return []
        if kind == 'ratios':
            ratios = self.ratios
            row = out.ratios_layout.encode(
                [stamp_ns], window_s=[ratios.window_s], peak=[_finite(ratios.peak())],
                rms=[_finite(ratios.rms())], seat_peak=[_finite(ratios.seat_peak)],
                seat_rms=[_finite(ratios.seat_rms)], sample_count=[ratios.sample_count])
            return [(out.ratios_id, row[0].tobytes())]
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        header = {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': out.frame_id}
        messages = []
        for (location, _), figures in zip(COMFORT_LOCATIONS, self.meters.figures()):
            fields = {name: _finite(getattr(figures, name)) for name in (
                'a_w', 'running_rms', 'mtvv', 'vdv', 'crest_factor', 'mtvv_ratio', 'vdv_ratio',
                'duration_s')}
            messages.append((out.comfort_id, out.writer.encode(COMFORT_TYPE, {
                'header': header, 'location': location, 'weighting': figures.weighting,
                'comfort': figures.comfort_text, **fields})))
        return messages

    def _flush_periodic(self) -> None:
        """The last ratio and comfort messages, after the last row."""
        if self.outputs is None:
            return
        for kind in ('ratios', 'comfort'):
            for channel, payload in self._messages(kind, self.last_row[0]):
                self.outputs.writer.write(channel, payload, self.last_row[1])

    def summary(self, wall_s: float, startup_s: float) -> ReplaySummary:
        log = self.log
        peak, rms, seat_peak, seat_rms = self.whole.ratios()
        comfort = None
        if self.meters is not None and self.samples:
            comfort = build_report(
                {name: LocationFigures(self.meters.fs, {self.options.weighting: figures})
                 for (name, _), figures in zip(COMFORT_LOCATIONS, self.meters.figures())},
                source=f'{log.path.name} {log.topic}',
                notes=('seat, head and torso rated at the log\'s nominal rate '
                       f'{self.meters.fs:.6g} Hz as sampled (gaps not resampled)',))
        problems = log.problems + self.driver_problems
        if self.comfort_off is not None:
            problems.append(self.comfort_off)
        if self.unanswered:
            problems.append(f'{self.unanswered} input samples were not answered by the model '
                            '(see the dropped samples above); they are not in OUT')
        writer = self.outputs.writer if self.outputs is not None else None
        return ReplaySummary(
            log=str(log.path), topic=log.topic or '', type_name=log.type_name or '',
            samples=self.samples, log_duration_s=log.stats.duration_s, wall_s=wall_s,
            startup_s=startup_s,
            peak_ratio=dict(zip(BODY_NAMES, peak.tolist())),
            rms_ratio=dict(zip(BODY_NAMES, rms.tolist())), seat_peak=seat_peak,
            seat_rms=seat_rms, comfort=comfort, problems=problems,
            out=str(writer.path) if writer else None,
            messages_written=writer.message_count if writer else 0)


def _finite(value):
    """NaN (undefined ratio) goes out as 0.0, as the node publishes it."""
    if np.ndim(value):
        array = np.asarray(value, dtype=float)
        return np.where(np.isfinite(array), array, 0.0).tolist()
    return float(value) if math.isfinite(value) else 0.0


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()
