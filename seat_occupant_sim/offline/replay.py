"""Offline replay: a logged drive's seat motion through the occupant model, as fast as it runs.

The engine behind ``replay``, ``comfort`` and the fleet: the log (bag/, pure I/O) is streamed
into the offline driver (offline.driver.simulate_samples) with the node's contract (contract.py:
gate limits, stale rule, vertical rule, comfort locations, field lists, cadence), so memory
stays flat in the log length and a log gives what the node gives. Ride comfort is rated from
the model's substeps (comfort.substep_comfort), like the node, so any input rate works.
Outputs, all optional but the summary:

- OUT.mcap, rosbag2-shaped: the input messages the model answered copied byte for byte
  (schema and QoS taken from the log), ``occupant/state`` for each of them,
  ``occupant/acceleration_ratios``, ``occupant/ride_comfort`` with
  ``occupant/health_exposure``, and ``occupant/markers`` (offline/replay_markers.py) at the node's
  rates; every message in the input's log time, so plots of the two files line up;
- a summary: whole-log peak and RMS acceleration ratios, ISO 2631-1 figures of the seat, head
  and torso (comfort.report) with the seat's health exposure (comfort.health), every problem
  met on the way, and in ``seat_input`` the vertical (auto: when it was found, how many
  samples were left out before it).

Same log and options give the same file, byte for byte: nothing depends on the wall clock.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.cadence import Cadence
from seat_occupant_sim.bag.definitions import MessageDefinition
from seat_occupant_sim.bag.fixed_cdr import (ACCELERATION_RATIOS_FIELDS, HEALTH_STRINGS,
                                             OCCUPANT_STATE_FIELDS, HeaderedLayout,
                                             health_exposure_fields, ride_comfort_fields)
from seat_occupant_sim.bag.qos import parse_profiles
from seat_occupant_sim.bag.seat_cdr import ANGULAR_KIND
from seat_occupant_sim.bag.seat_log import SeatBlock, SeatMotionLog, join_payloads
from seat_occupant_sim.bag.writer import DEFAULT_CHUNK_SIZE, DEFAULT_COMPRESSION, Ros2McapWriter
from seat_occupant_sim.comfort.background_comfort import BackgroundComfort
from seat_occupant_sim.comfort.health import assess_meter_figures, message_fields
from seat_occupant_sim.comfort.report import ComfortReport, LocationFigures, build_report
from seat_occupant_sim.comfort.seat_value import published_seat_values
from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
from seat_occupant_sim.in_order_thread import InOrderThread
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, ModelParams, Simulator
from seat_occupant_sim.model.running_ratios import RunningRatios
from seat_occupant_sim.model.seats import seat_text
from seat_occupant_sim.model.step import step_end_problems
from seat_occupant_sim.offline.driver import SampleResponse, simulate_samples
from seat_occupant_sim.offline.replay_markers import MarkerStream
from seat_occupant_sim.read_ahead import read_ahead
from seat_occupant_sim.seat_motion import SeatFrame
from seat_occupant_sim.seat_motion.seat_position import SeatPosition, seat_position_problem
from seat_occupant_sim.visual.marker_geometry import DEFAULT_RATE_HZ, DEFAULT_SCALE, MOTIONS

READ_AHEAD_BLOCKS = 4     # blocks read ahead of the model (of the log's block_size samples)
PREPARED_AHEAD = 4        # pieces of seat motion made ahead of the model (the driver's)
QUEUED_BATCHES = 2        # answered batches waiting for OUT's thread: memory stays flat


@dataclass(frozen=True)
class ReplayOptions:
    """What to replay and what to write; rates and window as the node's defaults."""

    out: Path | None = None
    overwrite: bool = False
    frame_id: str = 'seat'
    ratios_window_s: float = contract.RATIOS_WINDOW_S
    ratios_rate_hz: float = contract.RATIOS_RATE_HZ
    comfort_rate_hz: float = contract.COMFORT_RATE_HZ
    markers_rate_hz: float = DEFAULT_RATE_HZ        # 0: no markers in OUT
    markers_scale: float = DEFAULT_SCALE
    markers_motion: str = MOTIONS[0]
    weighting: str = contract.DEFAULT_WEIGHTING
    forward: str = contract.DEFAULT_FORWARD_AXIS
    seat_position_m: tuple[float, float, float] = contract.DEFAULT_SEAT_POSITION_M
    compression: str = DEFAULT_COMPRESSION
    chunk_size: int = DEFAULT_CHUNK_SIZE
    exposure_s: float | None = None     # health: the day's exposure time; None: the log's
    #: the log read and made seat motion on a thread of its own ahead of the model (a replay
    #: alone: the second core does it while the model steps); a fleet worker has no core to
    #: lend, and reads the log on a thread beside the model instead
    seat_motion_thread: bool = True

    def __post_init__(self) -> None:
        if self.exposure_s is not None and not 0 < self.exposure_s < math.inf:
            raise ValueError(f'exposure_s must be a positive time, got {self.exposure_s!r}')
        for name in ('ratios_window_s', 'ratios_rate_hz', 'comfort_rate_hz'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be positive, got {getattr(self, name)!r}')
        if self.weighting not in contract.VERTICAL_WEIGHTINGS:
            raise ValueError(f'weighting must be one of {contract.VERTICAL_WEIGHTINGS} (the '
                             f'vertical one; seat_x, seat_y use Wd), got {self.weighting!r}')
        problem = seat_position_problem(self.seat_position_m)
        if problem is not None:
            raise ValueError(problem)
        if not self.markers_rate_hz >= 0:
            raise ValueError(f'markers_rate_hz must be >= 0 (0: no markers), got '
                             f'{self.markers_rate_hz!r}')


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
    seat_input: dict = field(default_factory=dict)
    out: str | None = None
    unstable_step: list[str] = field(default_factory=list)   # why the figures are meaningless
    messages_written: int = 0
    log_start_ns: int | None = None     # log (receive) time of the first seat sample
    seat: dict | None = None            # the seat under the pelvis (Simulator.seat_summary)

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
            'seat_input': self.seat_input,
            'comfort': self.comfort.to_dict() if self.comfort else None,
            'problems': self.problems, 'out': self.out, 'unstable_step': self.unstable_step,
            'messages_written': self.messages_written, 'log_start_ns': self.log_start_ns,
            **({} if self.seat is None else {'seat': self.seat}),
        }

    def format_text(self) -> str:
        """Human summary: ratios table, comfort table, problems."""
        lines = [f'replayed {self.topic} ({self.type_name}) of {self.log}: {self.samples} '
                 f'samples, {self.log_duration_s:.3f} s of log in {self.wall_s:.2f} s '
                 f'({self.speed:.0f}x real time; {self.running_speed:.0f}x after the '
                 f'{self.startup_s:.2f} s model start-up)',
                 f'seat input: {self.seat_input.get("vertical", "")}; shows motion up to '
                 f'{_text(self.seat_input.get("bandwidth_hz"))} Hz (half its rate)',
                 f'seat position: {self.seat_input.get("seat_position", "")}',
                 f'seat: peak {self.seat_peak:.4g} m/s^2, rms {self.seat_rms:.4g} m/s^2',
                 *([] if self.seat is None else [seat_text(self.seat)]),
                 f'{"body":<10}{"peak AR":>10}{"rms AR":>10}   (whole log, absolute '
                 'acceleration over the seat\'s)']
        for name in BODY_NAMES:
            lines.append(f'{name:<10}{self.peak_ratio[name]:>10.4f}{self.rms_ratio[name]:>10.4f}'
                         if math.isfinite(self.peak_ratio[name]) else f'{name:<10}{"-":>10}'
                         f'{"-":>10}')
        if self.comfort is not None:
            lines.append(self.comfort.format_text())
        if self.out:
            lines.append(f'wrote {self.messages_written} messages to {self.out}')
        lines.extend(f'problem: {p}' for p in self.problems)
        lines.extend(f'UNSTABLE STEP, figures meaningless: {p}' for p in self.unstable_step)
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
        values = np.empty((1 + body.shape[1], len(seat)))  # channel by channel: numpy
        values[0], values[1:] = seat, body.T                # reduces contiguous rows faster
        np.maximum(self.peak, np.abs(values).max(axis=1), out=self.peak)
        self.sum2 += np.einsum('ij,ij->i', values, values)
        self.count += len(seat)

    def ratios(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        rms = np.sqrt(self.sum2 / max(self.count, 1))
        with np.errstate(divide='ignore', invalid='ignore'):
            return (self.peak[1:] / self.peak[0], rms[1:] / rms[0], float(self.peak[0]),
                    float(rms[0]))


class _Outputs:
    """The OUT file: topics, fast state rows, ratio and comfort messages in log-time order."""

    def __init__(self, options: ReplayOptions, log: SeatMotionLog, params: ModelParams) -> None:
        self.writer = Ros2McapWriter(options.out, chunk_size=options.chunk_size,
                                     compression=options.compression,
                                     overwrite=options.overwrite, background=True)
        metadata = log.channel.metadata if log.channel else {}
        definition = None
        if log.schema is not None and log.schema.encoding == 'ros2msg':
            definition = MessageDefinition(log.type_name, log.schema.data.decode(),
                                           metadata.get('topic_type_hash', ''))
        self.input_id = self.writer.add_topic(
            log.topic, log.type_name, definition=definition,
            qos_profiles=parse_profiles(metadata.get('offered_qos_profiles', '')))
        self.state_id, self.ratios_id, self.comfort_id, self.health_id = (
            self.writer.add_topic(contract.in_log(topic), contract.OUTPUT_TYPES[topic])
            for topic in (contract.STATE_TOPIC, contract.RATIOS_TOPIC, contract.COMFORT_TOPIC,
                          contract.HEALTH_TOPIC))
        self.layout = HeaderedLayout(options.frame_id, OCCUPANT_STATE_FIELDS)
        self.ratios_layout = HeaderedLayout(options.frame_id, ACCELERATION_RATIOS_FIELDS)
        self.frame_id = options.frame_id
        self._comfort_layouts: dict[tuple[str, str, str], HeaderedLayout] = {}
        self._health_layouts: dict[tuple[str, ...], HeaderedLayout] = {}
        self.markers = None
        if options.markers_rate_hz > 0:
            self.markers = MarkerStream(self.writer, params, options.frame_id,
                                        options.markers_rate_hz, options.ratios_window_s,
                                        options.markers_scale, options.markers_motion)

    def comfort_layout(self, location: str, weighting: str, comfort: str) -> HeaderedLayout:
        """The RideComfort layout of one location and comfort class (its strings)."""
        key = (location, weighting, comfort)
        if key not in self._comfort_layouts:
            self._comfort_layouts[key] = HeaderedLayout(self.frame_id,
                                                        ride_comfort_fields(*key))
        return self._comfort_layouts[key]

    def health_message(self, stamp_ns: int, fields: dict) -> bytes:
        """One HealthExposure (a layout per set of its strings)."""
        strings = tuple(fields[name] for name in HEALTH_STRINGS)
        if strings not in self._health_layouts:
            self._health_layouts[strings] = HeaderedLayout(self.frame_id,
                                                           health_exposure_fields(*strings))
        numbers = {k: v for k, v in fields.items() if k not in HEALTH_STRINGS}
        return self._health_layouts[strings].message(stamp_ns, **numbers)


def run_replay(path: str | Path, params: ModelParams, integration: IntegrationParams, *,
               topic: str | None = None, axis: str = contract.DEFAULT_VERTICAL_AXIS,
               remove_gravity: bool = contract.DEFAULT_REMOVE_GRAVITY,
               time_source: str = 'header', options: ReplayOptions = ReplayOptions(),
               progress: Callable[[float], None] | None = None,
               taps: Sequence[Callable] = (), csv=None) -> ReplaySummary:
    """Replay the seat motion of the log at ``path``; ``progress`` gets log seconds done,
    each of ``taps`` every answered block (a SampleResponse), e.g. to draw the drive;
    ``csv`` (a bag.csv_log.CsvFormat): ``path`` is a CSV read with it.

    ``axis`` is the vertical rule (contract.VERTICAL_AXES, 'auto' finds gravity).
    Raises SeatMotionError when the log has no usable seat motion, FileExistsError when OUT
    exists (and ``overwrite`` is off) and ValueError when OUT would be the log itself.
    """
    frame = SeatFrame(axis, options.forward, remove_gravity)
    log = SeatMotionLog(path, topic, time_source=time_source, csv=csv)
    if options.out is not None and _same_file(options.out, log.path):
        raise ValueError(f'{options.out} is the log being replayed: refusing to write over it')
    started = time.perf_counter()
    sim = Simulator(params, integration)             # loads the compiled kernel, once
    sim.set_seat_frequency(None)                     # a recorded ride: the parameter heart rate
    startup_s = time.perf_counter() - started
    replay = _Replay(log, sim, frame, options, progress, taps)
    try:
        replay.run()
    finally:
        if replay.outputs is not None:
            replay.outputs.writer.close()
    return replay.summary(time.perf_counter() - started, startup_s)


@dataclass
class _Periodic:
    """The ratio and comfort messages due in a batch, as (after row, channel, payload);
    a comfort cut is (row, None, (stamp, cut)) until ``figures`` (a Future of the meters'
    figures at each cut, worked out on the comfort thread) is in."""

    before: list                  # due before the batch's first row, at ``before_log_time``
    after: list
    figures: Future
    before_log_time: int | None


@dataclass
class _Batch:
    """An answered batch (a SampleResponse) for OUT, with its input rows' log times and
    payloads and the messages due in it."""

    response: SampleResponse
    payloads: list[bytes] | np.ndarray
    log_times: np.ndarray
    periodic: _Periodic


class _Replay:
    """One pass: feeds the driver, pairs its answers with the input rows, writes and meters."""

    def __init__(self, log: SeatMotionLog, sim: Simulator, frame: SeatFrame,
                 options: ReplayOptions, progress: Callable[[float], None] | None,
                 taps: Sequence[Callable]) -> None:
        self.log, self.sim, self.options, self.progress = log, sim, options, progress
        self.frame = frame
        self.position = SeatPosition(options.seat_position_m)
        self.taps = tuple(taps)
        self.outputs: _Outputs | None = None
        self.pending: list[SeatBlock] = []           # blocks fed whose rows are not all answered
        self.pending_lock = threading.Lock()          # fed on the driver's thread (_feed)
        self.whole = _WholeLogRatios()
        self.ratios = RunningRatios(options.ratios_window_s)
        self.ratio_cadence = Cadence(contract.period_ns(options.ratios_rate_hz))
        self.comfort_cadence = Cadence(contract.period_ns(options.comfort_rate_hz))
        self.meters = SubstepComfort(options.weighting, sim.dt, horizontal=log.horizontal,
                                     floor=sim.has_seat)
        self.metering: BackgroundComfort | None = None  # the meters' thread, from the first rows
        self.driver_problems: list[str] = []
        self.unanswered = 0
        self.rows_done = 0                            # input rows answered or skipped
        self.samples = 0
        self.origin: int | None = None
        self.first_log_time_ns: int | None = None
        self.last_row: tuple[int, int] | None = None     # (state stamp, log time) of last row
        # OUT is written on a thread of its own (_write), batch after batch: the model steps
        # on while a batch is encoded and framed and its comfort figures are waited for (the
        # main thread waited for them at every comfort message)
        self.writing: InOrderThread | None = None

    def run(self) -> None:
        run = simulate_samples(self.sim, self._feed(), frame=self.frame, position=self.position,
                               substeps=True, motion=self.options.out is not None,
                               prepare_ahead=PREPARED_AHEAD
                               if self.options.seat_motion_thread else 0)
        try:
            for response in run:
                self._answer(response)
        except _Stop:
            pass
        finally:         # stopped, even by Ctrl-C, OUT keeps every batch the model answered
            if self.metering is not None:
                self.metering.close()
            if self.writing is not None:
                self.writing.stop()
        if self.writing is not None:
            self.writing.drain()                      # its failure (a full disk) is raised
        self.driver_problems = list(run.problems) + self.driver_problems
        if self.last_row is not None:
            self._flush_periodic()

    def _comfort_thread(self) -> BackgroundComfort:
        """The meters on their thread, rating rows while the model steps on (from the first)."""
        if self.metering is None:
            self.metering = BackgroundComfort(self.meters)
        return self.metering

    def _metered(self) -> SubstepComfort:
        """The meters with every row so far in them."""
        return self.metering.wait() if self.metering is not None else self.meters

    def _feed(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Blocks for the driver, iterated on its thread (prepare_ahead); their log times and
        payloads wait in ``pending``, which the main thread takes from (_rows).

        The log is read on the seat motion's thread when it has one, else on its own: a
        thread more than the cores can run beside the model takes the model's core in turns
        (on two cores the stepping thread waited for a CPU a sixth of the time beside a
        reader, a seat-motion and a comfort thread; docs/performance.md)."""
        keep = self.options.out is not None
        blocks = self.log.blocks(keep_payloads=keep)
        if not self.options.seat_motion_thread:
            blocks = read_ahead(blocks, READ_AHEAD_BLOCKS, 'log reader')
        for index, block in enumerate(blocks):
            if keep and self.outputs is None:
                self.outputs = _Outputs(self.options, self.log, self.sim.params)
            if index == 0:
                self._first_block(block)
            if self.first_log_time_ns is None and len(block.log_time_ns):
                self.first_log_time_ns = int(block.log_time_ns[0])
            with self.pending_lock:
                self.pending.append(block)
            if self.meters.rotation:
                yield block.t_ns, np.hstack((block.xyz, block.angular))
            else:
                yield block.t_ns, block.xyz

    def _first_block(self, block: SeatBlock) -> None:
        """What the input carries decides what is rated: with angular motion the seat's
        rotation too (its kind: Imu angular velocity or Accel angular acceleration)."""
        kind = ANGULAR_KIND.get(self.log.type_name or '')
        if block.angular is not None and kind is not None and self.log.angular:
            self.position.angular = kind
            self.meters = SubstepComfort(self.options.weighting, self.sim.dt, horizontal=True,
                                         rotation=True, floor=self.sim.has_seat)
        elif self.position.active:
            raise ValueError(f'{self.log.topic} ({self.log.type_name}) carries no angular '
                             'motion: a seat position needs angular velocity (Imu) or '
                             'angular acceleration (Accel)')

    def _rows(self, rows: np.ndarray) -> tuple[np.ndarray, list[bytes] | np.ndarray | None]:
        """Log times and payloads of the input rows the driver answered (its row numbers);
        the rows it skipped (its cleaner dropped them) are counted and forgotten."""
        with self.pending_lock:
            return self._take_rows(rows)

    def _take_rows(self, rows: np.ndarray) -> tuple[np.ndarray, list[bytes] | np.ndarray | None]:
        pending = self.pending
        index = rows - self.rows_done
        used = int(index[-1]) + 1
        ends = np.cumsum([len(b.t_ns) for b in pending])
        needed = pending[:int(np.searchsorted(ends, used)) + 1]     # the blocks rows reach
        # the rows answered are in order, so with none dropped they are one slice (a view)
        picked = slice(int(index[0]), used) if used - int(index[0]) == len(index) else index
        log_times = np.concatenate([b.log_time_ns for b in needed])[picked]
        payloads = None
        if pending[0].payloads is not None:
            every = join_payloads([b.payloads for b in needed])
            payloads = (every[picked] if isinstance(every, np.ndarray)
                        else [every[i] for i in index.tolist()])
        self.unanswered += used - len(rows)
        self.rows_done += used
        while pending and used >= len(pending[0].t_ns):
            used -= len(pending.pop(0).t_ns)
        if pending and used:
            pending[0] = pending[0].tail(used)
        return log_times, payloads

    def _answer(self, r) -> None:
        if not len(r.t_ns):
            return
        log_times, payloads = self._rows(r.row)
        if not (np.isfinite(r.acceleration).all() and np.isfinite(r.seat_acceleration).all()):
            self.driver_problems.append('the model output became non-finite; replay stopped '
                                        'there')
            raise _Stop
        if self.origin is None:
            self.origin = int(r.state_t_ns[0])
        self.samples += len(r.t_ns)
        self.whole.update(r.ratio_seat, r.acceleration)
        periodic = self._periodic(r, log_times)
        for tap in self.taps:
            tap(r)
        self.last_row = (int(r.state_t_ns[-1]), int(log_times[-1]))
        if self.outputs is not None:
            if self.writing is None:
                self.writing = InOrderThread(self._write, QUEUED_BATCHES, 'out')
            self.writing.submit(_Batch(r, payloads, log_times, periodic))
        if self.progress is not None:
            self.progress((int(r.t_ns[-1]) - int(self.log.stats.first_t_ns or r.t_ns[0])) * 1e-9)

    def _periodic(self, r, log_times: np.ndarray) -> _Periodic | None:
        """Update ratios and comfort meters; the messages due (None for a summary)."""
        # made on the comfort thread; no horizontals: not rated
        comfort = partial(r.substeps.rows, self.meters.channels)
        if self.outputs is None:        # a summary: no messages, so no periods to cut at
            self._comfort_thread().update(comfort)
            return None
        # substep k ends at grid point k0 + k + 1; sample row i sits on grid point of state_t_ns
        substeps = len(r.substeps)
        sub_end_ns = int(r.state_t_ns[-1]) - (substeps - 1 - np.arange(substeps)) \
            * round(self.sim.dt * 1e9)
        sub_lo, half_step = 0, round(self.sim.dt * 0.5e9)
        inserts = self._ratio_inserts(r)
        cuts: list[int] = []                  # substep rows metered before each comfort cut
        for row in self.comfort_cadence.starts(r.t_ns).tolist():
            if row:
                sub_lo = int(np.searchsorted(sub_end_ns, int(r.state_t_ns[row - 1]) + half_step,
                                             side='right'))
            stamp = int(r.state_t_ns[row - 1]) if row else self.last_row[0]
            # its messages once the figures there are in (_write)
            inserts.append((row - 1, None, (stamp, len(cuts))))
            cuts.append(sub_lo)
        return _Periodic(before=[i for i in inserts if i[0] < 0],     # due before the first row
                         after=[i for i in inserts if i[0] >= 0],
                         figures=self._comfort_thread().figures_at(comfort, cuts),
                         before_log_time=self.last_row[1] if self.last_row else None)

    def _write(self, batch: _Batch) -> None:
        """A batch's messages into OUT (on OUT's thread): its input and state rows with the
        ratio, comfort and marker messages due among them, in log time, as the node publishes
        them."""
        out, periodic, r = self.outputs, batch.periodic, batch.response
        state = out.layout.encode(
            r.state_t_ns, sim_time=(r.state_t_ns - self.origin) * 1e-9,
            seat_displacement=r.seat_displacement, seat_velocity=r.seat_velocity,
            seat_acceleration=r.seat_acceleration, displacement=r.displacement,
            velocity=r.velocity, acceleration=r.acceleration,
            relative_displacement=r.relative_displacement)
        after = periodic.after + (out.markers.inserts(r) if out.markers is not None else [])
        figures = periodic.figures.result()

        def resolved(inserts):
            for row, channel, payload in inserts:
                if channel is None:                  # a comfort cut: (stamp, its figures)
                    stamp, cut = payload
                    yield from ((row, channel, message) for channel, message
                                in self._comfort_payloads(stamp, figures[cut]))
                else:
                    yield row, channel, payload
        for _, channel, payload in resolved(periodic.before):
            out.writer.write(channel, payload, periodic.before_log_time)
        out.writer.write_rows([out.input_id, out.state_id], [batch.payloads, state],
                              batch.log_times, after=list(resolved(after)))

    def _ratio_inserts(self, r) -> list[tuple[int, int | None, object]]:
        """The running ratios through the batch, a tick ending where each ratio message is
        due (and one at its end): those messages, as (row, channel, payload) inserts."""
        rows = len(r.t_ns)
        starts = self.ratio_cadence.starts(r.t_ns)
        ends = np.append(starts[starts > 0], rows)
        before = (self._ratio_row() if len(starts) and starts[0] == 0
                  else None)                                    # due before the batch's rows
        ticks = self.ratios.update_ticks((r.state_t_ns[ends - 1] - self.origin) * 1e-9,
                                         np.concatenate(([0], ends)), r.ratio_seat,
                                         r.acceleration)
        if not len(starts):
            return []
        due = len(ends) - 1
        columns = [figure[:due] for figure in (ticks.peak, ticks.rms, ticks.seat_peak,
                                               ticks.seat_rms, ticks.sample_count)]
        if before is not None:
            columns = [np.concatenate((first, rest)) for first, rest in zip(before, columns)]
        stamps = [int(r.state_t_ns[row - 1]) if row else self.last_row[0]
                  for row in starts.tolist()]
        return [(row, self.outputs.ratios_id, payload) for row, payload
                in zip((starts - 1).tolist(), self._ratio_messages(stamps, *columns))]

    def _ratio_row(self) -> list[np.ndarray]:
        """The running ratios now, as the message carries them: one row of each column
        _ratio_messages takes."""
        ratios = self.ratios
        return [np.array([value]) for value in (ratios.peak(), ratios.rms(), ratios.seat_peak,
                                                ratios.seat_rms, ratios.sample_count)]

    def _ratio_messages(self, stamps: list[int], peak: np.ndarray, rms: np.ndarray,
                        seat_peak: np.ndarray, seat_rms: np.ndarray,
                        count: np.ndarray) -> list[bytes]:
        """AccelerationRatios payloads of the ticks stamped ``stamps`` (a row a tick of each
        figure), one encode for all."""
        rows = self.outputs.ratios_layout.encode(
            stamps, window_s=np.full(len(stamps), self.ratios.window_s),
            peak=_published(peak), rms=_published(rms), seat_peak=_published(seat_peak),
            seat_rms=_published(seat_rms), sample_count=count)
        return [row.tobytes() for row in rows]

    def _comfort_payloads(self, stamp_ns: int, every: dict) -> list[tuple[int, bytes]]:
        """(channel, payload) of the comfort messages and health exposure of figures ``every``
        (SubstepComfort.figures) at ``stamp_ns``."""
        out = self.outputs
        messages = []
        seat_values = published_seat_values(every)
        for location, figures in every.items():
            layout = out.comfort_layout(location, figures.weighting, figures.comfort_text)
            messages.append((out.comfort_id, layout.message(
                stamp_ns, **{name: contract.published(getattr(figures, name))
                             for name in contract.COMFORT_FIELDS},
                **{contract.SEAT_FIELD: seat_values[location]})))
        health = assess_meter_figures(every)
        if health is not None:
            messages.append((out.health_id, out.health_message(stamp_ns, message_fields(health))))
        return messages

    def _flush_periodic(self) -> None:
        """The last ratio and comfort messages, after the last row."""
        if self.outputs is None:
            return
        stamp, log_time = self.last_row
        messages = [(self.outputs.ratios_id, payload) for payload in
                    self._ratio_messages([stamp], *self._ratio_row())]
        for channel, payload in messages + self._comfort_payloads(stamp,
                                                                  self._metered().figures()):
            self.outputs.writer.write(channel, payload, log_time)

    def summary(self, wall_s: float, startup_s: float) -> ReplaySummary:
        log = self.log
        peak, rms, seat_peak, seat_rms = self.whole.ratios()
        comfort = None
        period = log.stats.nominal_period_s
        bandwidth = 0.5 / period if period else None
        if self.frame.failure is not None:          # no vertical: no figure means anything
            peak = rms = np.full(len(BODY_NAMES), np.nan)
            seat_peak = seat_rms = math.nan
        elif self.samples:
            meters = self._metered()
            comfort = build_report(
                {name: LocationFigures(meters.fs, {figures.weighting: figures})
                 for name, figures in meters.figures().items()},
                source=f'{log.path.name} {log.topic}', notes=comfort_notes(meters, bandwidth),
                exposure_s=self.options.exposure_s)
        problems = log.problems + self.driver_problems
        dropped = self.unanswered - self.frame.left_out     # the others: seat_input says
        if dropped > 0 and self.outputs is not None:
            problems.append(f'{dropped} input samples were not answered by the model '
                            '(see the dropped samples above); they are not in OUT')
        writer = self.outputs.writer if self.outputs is not None else None
        return ReplaySummary(
            log=str(log.path), topic=log.topic or '', type_name=log.type_name or '',
            samples=self.samples, log_duration_s=log.stats.duration_s, wall_s=wall_s,
            startup_s=startup_s,
            peak_ratio=dict(zip(BODY_NAMES, peak.tolist())),
            rms_ratio=dict(zip(BODY_NAMES, rms.tolist())), seat_peak=seat_peak,
            seat_rms=seat_rms, comfort=comfort, problems=problems,
            seat_input=seat_input_dict(self.frame, bandwidth, self.position),
            out=str(writer.path) if writer else None,
            messages_written=writer.message_count if writer else 0,
            log_start_ns=self.first_log_time_ns, seat=self.sim.seat_summary(),
            unstable_step=step_end_problems(self.sim.params, self.sim.integration))


def _published(values: np.ndarray) -> np.ndarray:
    """NaN or inf (an undefined ratio) goes out as the node publishes it (contract.published)."""
    values = np.asarray(values, dtype=float)
    return np.where(np.isfinite(values), values, contract.UNDEFINED_OUT)


def _text(value) -> str:
    return '?' if value is None else f'{value:.6g}'


def comfort_notes(meters: SubstepComfort, bandwidth_hz: float | None) -> tuple[str, ...]:
    """What the comfort figures are of, for the report (the node rates them alike)."""
    shown = (f'the input shows seat motion up to {bandwidth_hz:.6g} Hz (half its rate); '
             'above that the figures hold only what interpolation between samples gives'
             if bandwidth_hz else 'the input rate is unknown')
    floor = (('input.mounting floor: seat is the seat surface (the pelvis on the seat the '
              'model carries), floor the input under it; the seat is modelled vertical only, so '
              'seat_x, seat_y and the seat\'s rotations are the floor\'s',)
             if contract.FLOOR_LOCATION in meters.vertical_locations else ())
    return floor + (
        f'rated from the model\'s {meters.substep_rate_hz:.6g} Hz substeps decimated to '
        f'{meters.fs:.6g} Hz: the seat as the model sees it (the input interpolated), head '
        'and torso as the model computes them', shown,
        'the occupant model is vertical only: seat_x, seat_y (Wd), seat_rx, seat_ry, '
        'seat_rz (We on the angular acceleration, with angular input: a_w and MTVV in '
        'rad/s², VDV in rad/s^1.75, no Annex C class) and seat_total (point '
        'vibration total value, ISO 2631-1 8.2) rate the seat alone' if meters.horizontal
        else 'the input is the vertical alone (one CSV column): no seat_x, seat_y or '
             'seat_total')


def seat_input_dict(frame: SeatFrame, bandwidth_hz: float | None,
                    position: SeatPosition) -> dict:
    """The vertical found (when, and how much of the log was left out before it), where the
    seat is and what the input can show, for the summary and JSON."""
    return {'vertical': frame.describe(), 'axis': frame.requested,
            'seat_position_m': position.r.tolist(), 'seat_position': position.describe(),
            'up': None if frame.up is None else [float(v) for v in frame.up],
            'tilt_from_sensor_z_deg': frame.tilt_deg, 'forward': frame.forward,
            'gravity_removed': frame.remove_gravity,
            'stable_gravity': frame.unresolved() is None, **frame.report(),
            'bandwidth_hz': bandwidth_hz}


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()
