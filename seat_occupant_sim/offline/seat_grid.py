"""The offline driver's seat motion on the model's grid: every step before the model's own.

A log's chunks are cleaned (SampleCleaner), moved to the seat (SeatPosition, (n, 6) input)
and levelled (SeatFrame), the seat's samples are put in SampleStreams by the live node's rule,
split into segments at long gaps, and the samples are grouped into the batches the model
answers; for each batch the seat acceleration at every grid point it steps through is worked
out here. Nothing of it reads the model's state (the grid, the segments and the batches
follow from the stamps alone), so the driver may run it on a thread of its own ahead of the
model (simulate_samples' prepare_ahead), and the model's thread only steps and records.

``pieces(chunks)`` yields, in the order the model takes them:

- ('segment', origin_ns, restart_model): grid index 0 at origin_ns; the model (if asked) and
  the seat integrator restart at rest;
- ('run', t_ns, accel, grid, rows, columns, start): a batch of samples to answer, their grid
  points, their input rows, how many comfort streams the substep rows carry and, for the
  first batch of a segment, the seat at its grid point 0 (else None); followed by one
  ('block', seat, streams, motion) for each block of at most BLOCK_STEPS steps the batch
  steps through: the seat at the block's half steps (2m + 1 values, both ends included),
  with substeps the comfort streams at its m full steps (m, columns), fore-aft and lateral
  then angular, and with motion the seat's velocity and displacement (SeatIntegrator, from
  rest at each segment's start) at the block's samples and at its end, (v, d, v_end, d_end).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import numpy as np

from seat_occupant_sim.seat_motion.sample_cleaner import SampleCleaner
from seat_occupant_sim.seat_motion.sample_stream import SampleStream
from seat_occupant_sim.seat_motion.seat_frame import SeatFrame
from seat_occupant_sim.seat_motion.seat_integrator import SeatIntegrator
from seat_occupant_sim.seat_motion.seat_position import SeatPosition, seat_axes

MAX_LISTED_GAPS = 20
BLOCK_STEPS = 20_000            # grid steps evaluated at once (bounds memory in long gaps)
SUBCHUNK = 16_384               # samples taken from an input chunk at once
MAX_BATCH_SUBSTEPS = 65_536     # substeps of one batch (bounds its rows): memory flat at any rate
_STREAM_CAPACITY = 4 * SUBCHUNK


class SeatGrid:
    """One log's seat motion on the grid of a model stepping ``dt`` (see the module docstring);
    gap reports go to ``problems``."""

    def __init__(self, dt: float, *, frame: SeatFrame, position: SeatPosition,
                 stale_after_s: float, stale_policy: str, max_abs_accel_m_s2: float,
                 gap_reset_s: float, corner_hz: float, reset: bool, substeps: bool,
                 motion: bool, problems: list[str]):
        self.frame = frame
        self.position = position
        self.cleaner = SampleCleaner(max_abs_accel_m_s2)
        self.problems = problems
        self._dt = float(dt)
        self._gap_reset_s = float(gap_reset_s)
        self._reset_model = reset
        self._substeps = substeps
        self._integrator = SeatIntegrator(self._dt, corner_hz) if motion else None
        self.stream = SampleStream(_STREAM_CAPACITY, stale_after_s, stale_policy)
        self.horizontal: tuple[SampleStream, ...] | None = None     # set by the first chunk
        self._rotation: tuple[SampleStream, ...] | None = None       # (n, 6) input only
        self.gaps = 0
        self.log_origin_ns: int | None = None
        self._last_stamp: int | None = None
        self._pending_t = np.empty(0, dtype=np.int64)
        self._pending_a = np.empty(0)
        self._pending_row = np.empty(0, dtype=np.int64)
        self._k = 0                     # the grid point the model will have reached
        self._fresh = True              # no batch yet in this segment

    def pieces(self, chunks: Iterable[tuple[np.ndarray, np.ndarray]]) -> Iterator[tuple]:
        """The pieces of the module docstring for the log ``chunks`` (t_ns, values)."""
        turning = False
        for t_ns, values in chunks:
            t_ns = np.asarray(t_ns, dtype=np.int64).reshape(-1)
            values = np.asarray(values, dtype=np.float64)
            values = values.reshape(t_ns.size, -1) if values.ndim == 2 \
                else values.reshape(-1, 1)
            if t_ns.size != values.shape[0] or values.shape[1] not in (1, 3, 6):
                raise ValueError(f'chunk arrays do not match: {t_ns.size} stamps, values '
                                 f'{values.shape} (n, n x 3 or n x 6 expected)')
            self._open_streams(values.shape[1])
            turning = turning or values.shape[1] == 6
            for start in range(0, t_ns.size, SUBCHUNK):
                stop = start + SUBCHUNK
                t_part, kept, rows = self.cleaner.clean(t_ns[start:stop], values[start:stop])
                if kept.shape[1] == 6:
                    yield from self._moved(*self.position.push(t_part, kept[:, :3],
                                                               kept[:, 3:], rows))
                else:
                    yield from self._readings(t_part, kept, rows)
                if self.frame.failure is not None:
                    yield from self._emit(flush=True)
                    return
        if turning:
            yield from self._moved(*self.position.finish())
        yield from self._emit(flush=True)

    def _open_streams(self, columns: int) -> None:
        """The horizontal (and angular) streams, at the first chunk that needs them."""
        def streams(count: int) -> tuple[SampleStream, ...]:
            return tuple(SampleStream(_STREAM_CAPACITY, self.stream.stale_after_s,
                                      self.stream.stale_policy) for _ in range(count))
        if self.horizontal is None and columns >= 3:
            self.horizontal = streams(2)
        if self._rotation is None and columns == 6:
            self._rotation = streams(3)
            for stream in self._rotation:
                stream.origin_ns = self.stream.origin_ns

    def _moved(self, seat, angular) -> Iterator[tuple]:
        """Readings moved to the seat (SeatPosition), and the seat's angular acceleration."""
        yield from self._readings(seat.t_ns, seat.linear, seat.rows, seat.sensor)
        if self.frame.failure is not None or not angular.t_ns.size:
            return
        self._turn(angular.t_ns,
                   angular.alpha @ seat_axes(self.frame.up, self.frame.forward_axis).T)

    def _readings(self, t_ns: np.ndarray, values: np.ndarray, rows: np.ndarray,
                  sensor: np.ndarray | None = None) -> Iterator[tuple]:
        """Readings (n, 3) through the seat frame, or vertical values (n, 1), for the model;
        ``sensor``: the sensor's own readings where the seat's differ (gravity's)."""
        t_ns, seat, rows = self._seat(t_ns, values, rows, sensor)
        if t_ns is not None and t_ns.size:
            yield from self._take(t_ns, seat, rows)

    def _turn(self, t_ns: np.ndarray, alpha: np.ndarray) -> None:
        """The seat's angular acceleration into its streams (none before the segment starts)."""
        if self.log_origin_ns is None:
            return
        keep = t_ns >= self.stream.origin_ns
        if not keep.all():
            t_ns, alpha = t_ns[keep], alpha[keep]
        for column, stream in enumerate(self._rotation):
            stream.extend(t_ns, alpha[:, column])

    def _seat(self, t_ns: np.ndarray, values: np.ndarray, rows: np.ndarray,
              sensor: np.ndarray | None = None):
        """(stamps, seat (n, 3) fore-aft/lateral/vertical or (n, 1) vertical, input rows) of
        the samples with seat motion (those read while the seat frame still searched for the
        vertical are left out: it counts them), or Nones once the seat frame has no seat
        axes for its settings (its failure is reported)."""
        if values.shape[1] == 1 or not len(t_ns):
            return t_ns, values, rows
        seat = self.frame.transform(t_ns, values, sensor)
        if seat is None:
            return None, None, None
        known = ~np.isnan(seat[:, 2])
        if known.all():
            return t_ns, seat, rows
        return t_ns[known], seat[known], rows[known]

    def _take(self, t_ns: np.ndarray, seat: np.ndarray, rows: np.ndarray) -> Iterator[tuple]:
        """Queue accepted samples, restarting at long gaps, and batch what can be answered."""
        accel = seat[:, -1]
        if self.log_origin_ns is None:
            self.log_origin_ns = int(t_ns[0])
            yield self._start_segment(int(t_ns[0]), restart_model=self._reset_model)
        previous = np.concatenate(([self._last_stamp if self._last_stamp is not None
                                    else t_ns[0]], t_ns[:-1]))
        gaps_s = (t_ns - previous) * 1e-9
        self._report_gaps(previous, gaps_s)
        restarts = set(np.flatnonzero(gaps_s > self._gap_reset_s).tolist())
        edges = sorted({0, t_ns.size, *restarts})
        for lo, hi in zip(edges, edges[1:]):
            if lo in restarts:
                yield from self._emit(flush=True)
                yield self._start_segment(int(t_ns[lo]), restart_model=True)
            self.stream.extend(t_ns[lo:hi], accel[lo:hi])
            if self.horizontal is not None:
                for column, stream in enumerate(self.horizontal):
                    stream.extend(t_ns[lo:hi], seat[lo:hi, column])
            self._pending_t = np.concatenate((self._pending_t, t_ns[lo:hi]))
            self._pending_a = np.concatenate((self._pending_a, accel[lo:hi]))
            self._pending_row = np.concatenate((self._pending_row, rows[lo:hi]))
            self._last_stamp = int(t_ns[hi - 1])
            yield from self._emit(flush=False)

    def _report_gaps(self, previous: np.ndarray, gaps_s: np.ndarray) -> None:
        stale = 'at rest' if self.stream.stale_policy == 'zero' else 'held (stale policy hold)'
        for i in np.flatnonzero(gaps_s > self.stream.stale_after_s):
            self.gaps += 1
            if self.gaps > MAX_LISTED_GAPS:
                continue
            at = (int(previous[i]) - self.log_origin_ns) * 1e-9
            if gaps_s[i] > self._gap_reset_s:
                action = 'model restarted at rest at the next sample'
            else:
                action = f'seat held {self.stream.stale_after_s:g} s, then {stale}'
            self.problems.append(f'gap of {gaps_s[i]:.3f} s after t = {at:.4f} s: {action}')

    def unlisted_gaps(self) -> str | None:
        """The line that counts the gaps past the first MAX_LISTED_GAPS, None if none."""
        if self.gaps <= MAX_LISTED_GAPS:
            return None
        return (f'{self.gaps - MAX_LISTED_GAPS} more gaps longer than '
                f'{self.stream.stale_after_s:g} s not listed')

    def _start_segment(self, origin_ns: int, restart_model: bool) -> tuple:
        """Grid index 0 at origin_ns, the streams empty: the piece that tells the model."""
        for stream in self._streams:
            stream.clear()
            stream.origin_ns = origin_ns
        self._k = 0
        self._fresh = True
        if self._integrator is not None:
            self._integrator.reset()
        return ('segment', origin_ns, restart_model)

    def _emit(self, flush: bool) -> Iterator[tuple]:
        """Batch the queued samples whose grid point the known samples cover (all if flush)."""
        if self._pending_t.size == 0:
            return
        since_origin_s = (self._pending_t - self.stream.origin_ns) * 1e-9
        grid = np.rint(since_origin_s / self._dt).astype(np.int64)
        if flush:
            count = grid.size
        else:      # every stream covers it (the angular one may lag a sample, SeatPosition)
            newest = [stream.newest_time_s for stream in self._streams]
            covered = (-np.inf if None in newest else min(newest)) + 1e-12
            count = int(np.searchsorted(grid * self._dt, covered, side='right'))
        while count:
            take = count
            if self._substeps:      # substeps held per batch bounded (100 Hz input: 100 each)
                take = max(1, int(np.searchsorted(grid[:count], self._k + MAX_BATCH_SUBSTEPS,
                                                  side='right')))
            start = None
            if self._fresh:         # the seat where the segment's first batch stands
                start = float(self.stream.values_at(np.array([self._k * self._dt]))[0])
                self._fresh = False
            yield ('run', self._pending_t[:take], self._pending_a[:take], grid[:take],
                   self._pending_row[:take], len(self._comfort_streams), start)
            yield from self._blocks(grid[:take])
            self._pending_t = self._pending_t[take:]
            self._pending_a = self._pending_a[take:]
            self._pending_row = self._pending_row[take:]
            grid, count = grid[take:], count - take

    def _blocks(self, grid: np.ndarray) -> Iterator[tuple]:
        """('block', ...) pieces from the current grid point to the batch's last, ``grid``
        its samples' grid points."""
        dt, target = self._dt, int(grid[-1])
        i = int(np.searchsorted(grid, self._k, side='right'))     # samples at the current point
        while self._k < target:
            first = self._k
            last = min(first + BLOCK_STEPS, target)
            m = last - first
            seat = self.stream.values_on_grid(first, 0.5, 2 * m + 1, dt)
            motion = None
            if self._integrator is not None:
                j = int(np.searchsorted(grid, last, side='right'))
                motion = (*self._integrator.update(seat, at=2 * (grid[i:j] - first)),
                          self._integrator.velocity, self._integrator.displacement)
                i = j
            columns = None
            if self._substeps:
                columns = np.empty((m, len(self._comfort_streams)), order='F')
                for column, stream in enumerate(self._comfort_streams):
                    stream.values_on_grid(first + 1, 1.0, m, dt, out=columns[:, column])
            for stream in self._streams:
                stream.drop_before(last * dt)
            self._k = last
            yield ('block', seat, columns, motion)

    @property
    def _streams(self) -> tuple[SampleStream, ...]:
        return (self.stream,) + self._comfort_streams

    @property
    def _comfort_streams(self) -> tuple[SampleStream, ...]:
        """What substep rows carry after the bodies: fore-aft, lateral, then angular."""
        return (self.horizontal or ()) + (self._rotation or ())
