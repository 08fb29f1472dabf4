"""Offline driver: a log of sampled seat acceleration through the occupant model.

Used by the offline engine (replay, comfort). The log arrives as chunks (t_ns int64, values)
in stamp order, values either raw readings (n, 3) in sensor axes, turned into seat motion by
a SeatFrame (the node's vertical rule, after the checks below), readings with their angular
vector (n, 6: linear, then angular; moved to the seat by a SeatPosition first, and the
seat's roll, pitch and yaw rated), or (n,) vertical seat acceleration already gravity-free;
memory stays flat in the log length because the driver keeps only what it has not emitted
yet. How it proceeds, deterministically:

- Samples that could not be real are dropped before anything else sees them, by the
  SampleCleaner (seat_motion/sample_cleaner.py: non-finite, an axis above the node's gate
  limit, a stamp equal to an earlier one or older), counted in ``problems``; each answer carries the input
  row number of its sample.
- Readings read while the SeatFrame still searches for the vertical (auto) are left out, as
  the node leaves them out; the frame counts them and says when it found the vertical.
- The model time 0 is the stamp of the first sample with seat motion; the model steps on its
  own dt grid, the seat acceleration at each grid point taken from a SampleStream with the
  live node's rule (linear interpolation by stamp; a gap longer than stale_after_s is held
  that long and then follows stale_policy, 'zero' = seat at rest), so a log replayed gives
  what the live node gave when every sample arrived within its input delay.
- With ``substeps``, each batch also carries the seat (vertical and, for readings, levelled
  horizontal) and body accelerations of every model substep it stepped: what comfort is
  rated from (comfort.substep_comfort), and for (n, 6) input the seat's angular acceleration
  in its levelled axes; kept as the model's blocks, each the batch's own, and put into
  rows by whoever rates them (Substeps.rows: the comfort thread in a replay).
- With a seat under the pelvis (sim.has_seat, input.mounting floor) the input is the floor:
  the seat in every answer is the seat surface (the pelvis: the floor's motion plus the
  pelvis's relative to it), the floor's acceleration beside it, and the substep rows carry
  the floor after the bodies (rated as location floor).
- Each sample is answered with the state at the grid point nearest its stamp (at most dt/2
  away): seat acceleration, velocity and displacement (SeatIntegrator, drift-controlled),
  body displacement (absolute and relative to the seat), absolute velocity and absolute
  acceleration, as arrays per emitted batch; with motion=False only the accelerations (what
  ratios and comfort need: the seat integrator is then not run).
- A gap longer than gap_reset_s is not stepped through: the occupant has long settled, so
  the model and the seat integrator restart at rest and the grid restarts at the next
  sample (reported). Shorter gaps are stepped through in bounded blocks.

Everything up to the seat on the model's grid (cleaning, the seat position, levelling, the
streams, the segments and the batches) is SeatGrid's (offline/seat_grid.py): it reads only
stamps and readings, so with prepare_ahead it runs on a thread of its own ahead of the model,
and the stepping thread only steps, records and integrates the seat.

The caller configures the Simulator (heart rate: sim.set_seat_frequency(None) for a log).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.substep_comfort import COMFORT_BODIES
from seat_occupant_sim.offline.seat_grid import SeatGrid
from seat_occupant_sim.read_ahead import read_ahead
from seat_occupant_sim.seat_motion.seat_frame import SeatFrame
from seat_occupant_sim.seat_motion.seat_position import SeatPosition

DEFAULT_GAP_RESET_S = contract.GAP_RESET_S


@dataclass(frozen=True)
class SubstepBlock:
    """One model call's m substeps, each array the batch's own: the seat acceleration the
    model saw (the seat surface with a seat under the pelvis), the absolute body
    accelerations (m, 6), the floor under a seat (or None) and the interpolated streams
    (m, k: fore-aft, lateral, then angular; k may be 0)."""

    seat: np.ndarray
    bodies: np.ndarray
    floor: np.ndarray | None
    streams: np.ndarray


@dataclass(frozen=True)
class Substeps:
    """Every model substep of a batch at the substep rate 1/dt, as comfort rates it: rows
    (m, 3) vertical seat acceleration the model saw, then the absolute acceleration of the
    contract.COMFORT_BODY_NAMES (with a seat under the pelvis: the seat surface, the bodies,
    then the floor, one column more), and for readings (m, 5) the levelled fore-aft and lateral
    seat acceleration (m/s^2), with angular input (m, 8) the seat's angular acceleration
    about fore-aft, lateral and vertical (rad/s^2).

    Kept as the model's blocks and put into rows by whoever rates them (``rows``): in a
    replay that is the comfort thread, so the stepping thread only copies the bodies out of
    the model's buffer."""

    blocks: tuple[SubstepBlock, ...]
    width: int

    def __len__(self) -> int:
        return sum(block.seat.size for block in self.blocks)

    def rows(self, columns: int | None = None) -> np.ndarray:
        """The first ``columns`` (all if None) of the rows (m, width), column by column in
        memory (order F): each column is written whole."""
        width = self.width if columns is None else min(columns, self.width)
        rows = np.empty((len(self), width), order='F')
        done = 0
        for block in self.blocks:
            part = rows[done:done + block.seat.size]
            part[:, 0] = block.seat
            for column, body in enumerate(COMFORT_BODIES[:width - 1], 1):
                part[:, column] = block.bodies[:, body]
            at = 1 + len(COMFORT_BODIES)
            if block.floor is not None and at < width:
                part[:, at] = block.floor
                at += 1
            if at < width:
                part[:, at:] = block.streams[:, :width - at]
            done += block.seat.size
        return rows


@dataclass(frozen=True)
class SampleResponse:
    """The model's answer to a batch of consecutive samples (arrays of one length k); the
    seat's and bodies' velocity and displacement are None unless the run was asked for
    ``motion`` (a summary needs accelerations only)."""

    t_ns: np.ndarray                  # (k,) int64 sample stamps
    row: np.ndarray                   # (k,) int64 row of each sample in the input fed
    state_t_ns: np.ndarray            # (k,) int64 instant of the state (nearest grid point)
    sample_acceleration: np.ndarray   # (k,) the samples' own values, m/s^2
    seat_acceleration: np.ndarray     # (k,) seat acceleration driving the model there, m/s^2
    seat_velocity: np.ndarray | None          # (k,) m/s, drift-controlled
    seat_displacement: np.ndarray | None      # (k,) m, drift-controlled
    displacement: np.ndarray | None           # (k, 6) absolute body displacement, m
    relative_displacement: np.ndarray | None  # (k, 6) body minus seat, m
    velocity: np.ndarray | None               # (k, 6) absolute body velocity, m/s
    acceleration: np.ndarray          # (k, 6) absolute body acceleration, m/s^2
    substeps: Substeps | None = None
    floor_acceleration: np.ndarray | None = None   # (k,) with a seat under the pelvis, m/s^2
    seat_travel: np.ndarray | None = None   # (k, 2) pelvis and frame over the floor, m (motion)

    @property
    def ratio_seat(self) -> np.ndarray:
        """The seat acceleration the ARs are relative to: the samples' own, or with a seat
        under the pelvis the seat surface's (the ARs as the paper defines them)."""
        return self.sample_acceleration if self.floor_acceleration is None \
            else self.seat_acceleration

    def __len__(self) -> int:
        return int(self.t_ns.size)


def simulate_samples(sim, chunks: Iterable[tuple[np.ndarray, np.ndarray]], *,
                     frame: SeatFrame | None = None, position: SeatPosition | None = None,
                     stale_after_s: float = contract.STALE_TIMEOUT_S,
                     stale_policy: str = contract.DEFAULT_STALE_POLICY,
                     max_abs_accel_m_s2: float = contract.MAX_ABS_ACCEL_M_S2,
                     corner_hz: float = 0.1, gap_reset_s: float = DEFAULT_GAP_RESET_S,
                     reset: bool = True, substeps: bool = False,
                     motion: bool = True, prepare_ahead: int = 0) -> SampleSimulation:
    """Iterable of SampleResponse batches for the log ``chunks``; its .problems fill as it runs.

    sim is a seat_occupant_sim.model.Simulator; reset=True starts it from rest; ``frame``
    turns (n, 3) readings into seat motion (a default SeatFrame, vertical auto, if None);
    ``position`` moves (n, 6) readings to the seat (a SeatPosition: where the seat is, what
    the angular part is; the seat at the sensor, angular velocity, if None).
    ``prepare_ahead`` > 0: the chunks are read and made seat motion on the model's grid
    (SeatGrid: nothing the model computes) on a thread of their own, that many pieces ahead
    of the model; ``chunks`` is then iterated on that thread.
    """
    frame = frame or SeatFrame(max_gap_s=stale_after_s)
    position = position or SeatPosition(max_gap_s=stale_after_s)
    return SampleSimulation(sim, chunks, frame=frame, position=position,
                            stale_after_s=stale_after_s,
                            stale_policy=stale_policy, max_abs_accel_m_s2=max_abs_accel_m_s2,
                            corner_hz=corner_hz, gap_reset_s=gap_reset_s, reset=reset,
                            substeps=substeps, motion=motion, prepare_ahead=prepare_ahead)


class SampleSimulation:
    """One pass of a log through a Simulator (see the module docstring); iterate it once."""

    def __init__(self, sim, chunks: Iterable[tuple[np.ndarray, np.ndarray]], *,
                 frame: SeatFrame, position: SeatPosition, stale_after_s: float,
                 stale_policy: str,
                 max_abs_accel_m_s2: float, corner_hz: float, gap_reset_s: float, reset: bool,
                 substeps: bool, motion: bool, prepare_ahead: int = 0):
        if not gap_reset_s > stale_after_s:
            raise ValueError(f'gap_reset_s ({gap_reset_s!r}) must exceed stale_after_s '
                             f'({stale_after_s!r})')
        self.problems: list[str] = []
        self._sim = sim
        self._chunks = chunks
        self._dt = float(sim.dt)
        self._seat_grid = SeatGrid(self._dt, frame=frame, position=position,
                                   stale_after_s=stale_after_s, stale_policy=stale_policy,
                                   max_abs_accel_m_s2=max_abs_accel_m_s2,
                                   gap_reset_s=gap_reset_s, corner_hz=corner_hz, reset=reset,
                                   substeps=substeps, motion=motion, problems=self.problems)
        self.frame = frame
        self.position = position
        self._substeps = substeps
        self._motion = motion
        self._prepare_ahead = int(prepare_ahead)
        self._origin_ns = 0
        self._k = 0
        self._current: tuple[float, float, float, np.ndarray, float] | None = None
        self._used = False

    def __iter__(self) -> Iterator[SampleResponse]:
        if self._used:
            raise RuntimeError('a SampleSimulation runs once; call simulate_samples again')
        self._used = True
        pieces = self._seat_grid.pieces(self._chunks)
        if self._prepare_ahead > 0:
            pieces = read_ahead(pieces, self._prepare_ahead, 'seat motion')
        pieces = iter(pieces)
        for kind, *piece in pieces:
            if kind == 'run':
                yield self._run(*piece, blocks=pieces)
            else:
                self._start_segment(*piece)
        self._finish()

    def _start_segment(self, origin_ns: int, restart_model: bool) -> None:
        """Grid index 0 at origin_ns, with the model (optionally) and the seat at rest."""
        if restart_model:
            self._sim.reset()
        self._origin_ns = origin_ns
        self._k = 0
        self._current = None

    def _seat_point(self, floor: float) -> tuple[float, float, float, np.ndarray, float]:
        """State at the current grid point when nothing has been stepped yet in this segment,
        ``floor`` the input there (the seat integrator is at rest): seat surface
        (acceleration, velocity, displacement), bodies, input."""
        d, v, a = self._sim.pelvis_relative
        return (floor + a, 0.0 + v, 0.0 + d,
                self._sim.relative_acceleration + floor + a, floor)

    def _run(self, t_ns: np.ndarray, accel: np.ndarray, grid: np.ndarray,
             rows_in: np.ndarray, columns: int, start: float | None,
             blocks: Iterator[tuple]) -> SampleResponse:
        """Step the model through the grid points of these samples, recording each state.

        One Simulator.advance per block of grid steps (a call per sample would cost more in
        Python than the model does), the seat on it the next of ``blocks`` (SeatGrid's);
        each sample takes the state at the end of its step.
        """
        count = t_ns.size
        motion = self._motion
        on_seat = self._sim.has_seat           # the input is the floor under a seat
        seat_a, body_a, floor_a = np.empty(count), np.empty((count, 6)), np.empty(count)
        if motion:
            seat_v, seat_d = np.empty(count), np.empty(count)
            rel_d, rel_v = np.empty((count, 6)), np.empty((count, 6))
            travel = np.empty((count, 2)) if on_seat else None
        sim, dt = self._sim, self._dt
        if self._current is None:
            self._current = self._seat_point(start)
        substeps: list[SubstepBlock] | None = [] if self._substeps else None
        i = int(np.searchsorted(grid, self._k, side='right'))     # samples at the current point
        seat_a[:i], body_a[:i], floor_a[:i] = (self._current[0], self._current[3],
                                               self._current[4])
        if motion:
            seat_v[:i], seat_d[:i] = self._current[1], self._current[2]
            rel_d[:i], rel_v[:i] = sim.displacement, sim.velocity
        floor_v = floor_d = 0.0        # the input's velocity and displacement (with motion)
        while i < count:
            _, seat, streams, seat_motion = next(blocks)
            first = self._k
            m = seat.size // 2                         # the block's steps (SeatGrid's bound)
            last = first + m
            j = int(np.searchsorted(grid, last, side='right'))
            steps = grid[i:j] - first                               # 1 .. last - first
            if motion:
                seat_v[i:j], seat_d[i:j], floor_v, floor_d = seat_motion
            body = sim.advance(seat)
            surface = sim.last_seat_accelerations[:, 0] if on_seat else seat[2::2]
            if substeps is not None:     # the model's buffers are rewritten by its next call
                substeps.append(SubstepBlock(surface.copy() if on_seat else surface,
                                             body.copy(), seat[2::2] if on_seat else None,
                                             streams))
            seat_a[i:j] = surface[steps - 1]
            floor_a[i:j] = seat[2 * steps]
            body_a[i:j] = body[steps - 1]
            if motion:
                rel_d[i:j] = sim.last_displacements[steps - 1]
                rel_v[i:j] = sim.last_velocities[steps - 1]
                if on_seat:          # the seat surface rides the floor by the pelvis's own
                    travel[i:j] = sim.last_seat_displacements[steps - 1]
                    seat_d[i:j] += travel[i:j, 0]
                    seat_v[i:j] += sim.last_seat_velocities[steps - 1, 0]
            self._k = last
            d, v, _ = sim.pelvis_relative
            self._current = (float(surface[-1]), floor_v + v, floor_d + d, body[-1].copy(),
                             float(seat[-1]))
            i = j
        origin = self._origin_ns
        state_t_ns = origin + np.rint(grid * dt * 1e9).astype(np.int64)
        kinematics = ((seat_v, seat_d, rel_d + seat_d[:, None], rel_d, rel_v + seat_v[:, None])
                      if motion else (None,) * 5)
        return SampleResponse(t_ns.copy(), rows_in.copy(), state_t_ns, accel.copy(), seat_a,
                              *kinematics, body_a,
                              None if substeps is None else Substeps(
                                  tuple(substeps), len(COMFORT_BODIES) + 1 + on_seat + columns),
                              floor_a if on_seat else None, travel if motion else None)

    def _finish(self) -> None:
        """Summaries of what was dropped and how many gaps were not listed one by one."""
        seat_grid = self._seat_grid
        readings = seat_grid.horizontal is not None
        unresolved = self.frame.unresolved() if readings else None
        if unresolved is not None:
            self.problems.append(f'no seat motion: {unresolved}')
        if self.frame.notice:
            self.problems.append(self.frame.notice)
        if seat_grid.log_origin_ns is None and unresolved is None:
            self.problems.append('no valid sample in the log')
        unlisted = seat_grid.unlisted_gaps()
        if unlisted:
            self.problems.append(unlisted)
        self.problems.extend(seat_grid.cleaner.problems())
        if not self._sim.is_finite():
            self.problems.append('the model state became non-finite')
