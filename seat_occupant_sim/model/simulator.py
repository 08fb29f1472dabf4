"""The stepping API: a model state advanced by whole ticks of seat acceleration.

``advance`` takes the seat acceleration on the half-step grid of one tick (2n + 1 points for n
steps: RK stages sit at t, t + dt/2 and t + dt) and returns the absolute body accelerations at
the end of each step, in a buffer the simulator owns. The 'numba' backend runs the whole tick in
one compiled call without allocating (aot.kernel: built ahead of time when current, else
numba's JIT; 'jit' always the JIT); 'python' steps the reference (dynamics.py: the same
equations, equations.py, run as plain Python).
Both keep the state in the same workspace layout (integrators.WORK_SHAPE).
"""

import math
from dataclasses import dataclass

import numpy as np

from seat_occupant_sim.model import aot
from seat_occupant_sim.model.dynamics import state_derivative
from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS, heart_rate_hz
from seat_occupant_sim.model.friction import warn_about_friction
from seat_occupant_sim.model.integrators import (
    METHOD_CODES, SEAT_STATES, STATE_ROW, TABLEAUX, WORK_SHAPE, rk_step)
from seat_occupant_sim.model.packing import pack
from seat_occupant_sim.model.params import IntegrationParams, ModelParams

BACKENDS = ('numba', 'jit', 'python')


@dataclass(frozen=True)
class SimState:
    """A snapshot of everything that evolves: restore() puts it back."""

    time: float
    x: tuple[float, ...]            # y_0..y_5 (m), y'_0..y'_5 (m/s), relative to the seat
    #                                 (with a seat: then u_p, u_f, u_p', u_f' to the floor)
    relative_acceleration: tuple[float, ...]
    heart_phase_beats: float
    seat_hz: float | None


class Simulator:
    """Muksian & Nash occupant driven by seat acceleration, integrated with a fixed step."""

    def __init__(self, params: ModelParams, integration: IntegrationParams | None = None,
                 backend: str = 'numba'):
        if backend not in BACKENDS:
            raise ValueError(f'backend must be one of {BACKENDS}, got {backend!r}')
        self.params = params
        self.integration = integration or IntegrationParams()
        self.backend = backend
        warn_about_friction(self.params, self.integration)
        self._dt = self.integration.dt
        self._work = np.zeros((WORK_SHAPE[0], SEAT_STATES) if params.seat else WORK_SHAPE)
        self._state = self._work[STATE_ROW]          # views into the workspace
        self._rel_acc = self._work[0, 6:12]
        self._outputs = 8 if params.seat else 6       # with a seat: the pelvis and the frame
        self._acc = np.zeros((1, self._outputs))
        self._states = np.zeros((1, self._work.shape[1]))  # state at each step's end
        self._seat_hz: float | None = None
        self._heart_hz = params.heart_rate_bpm / 60.0
        self._travel = params.seat.free_travel if params.seat and params.seat.suspended else 0.0
        self._advance = self._advance_python
        self._packed = pack(params)
        self.reset()
        if backend != 'python':
            self._kernel = (aot.kernel if backend == 'numba' else aot.jit_kernel)('advance')
            self._method = METHOD_CODES[self.integration.method]
            self._advance = self._advance_numba
            self._advance_numba(np.zeros(1), 0)  # load (or compile) the kernel now, not mid-run
            self.reset()

    @property
    def dt(self) -> float:
        return self._dt

    @property
    def time(self) -> float:
        """Model time since reset, s."""
        return self._time

    @property
    def displacement(self) -> np.ndarray:
        """Displacement of each body relative to the seat, m (a copy)."""
        return self._state[:6].copy()

    @property
    def velocity(self) -> np.ndarray:
        """Velocity of each body relative to the seat, m/s (a copy)."""
        return self._state[6:12].copy()

    @property
    def relative_acceleration(self) -> np.ndarray:
        """y'' of each body at sim.time, m/s^2 (zero after reset until the first advance)."""
        return self._rel_acc.copy()

    @property
    def has_seat(self) -> bool:
        """Whether a seat is under the pelvis (input.mounting floor): the input is the floor."""
        return self.params.seat is not None

    @property
    def pelvis_relative(self) -> tuple[float, float, float]:
        """The pelvis's (displacement m, velocity m/s, acceleration m/s^2) relative to the
        floor now: the seat surface's motion over the input's (zeros without a seat)."""
        if not self.has_seat:
            return 0.0, 0.0, 0.0
        return float(self._state[12]), float(self._state[14]), float(self._work[0, 14])

    @property
    def seat_travel(self) -> np.ndarray:
        """(2,) the pelvis's and the suspended frame's displacement over the floor now, m
        (zeros without a seat; the frame's stays zero on a cushion alone)."""
        return self._state[12:14].copy() if self.has_seat else np.zeros(2)

    def seat_summary(self) -> dict | None:
        """The seat under the pelvis and what its suspension did since reset (end-stop
        contacts, largest travel), as the replay summary and the node's diagnostics give
        it; None with input.mounting seat."""
        seat = self.params.seat
        if seat is None:
            return None
        suspended = seat.suspended
        return {'mounting': 'floor', 'preset': seat.name, 'suspended': suspended,
                'free_travel_m': seat.free_travel if suspended else None,
                'end_stop_contacts': self.end_stop_contacts if suspended else None,
                'max_travel_m': self.max_travel if suspended else None}

    @property
    def last_seat_accelerations(self) -> np.ndarray:
        """(n, 2) absolute accelerations of the pelvis (the seat surface) and the suspended
        frame at the end of each step of the last advance (a view; needs has_seat)."""
        return self._acc[:self._n_last, 6:8]

    @property
    def last_seat_displacements(self) -> np.ndarray:
        """(n, 2) displacements of the pelvis and the frame relative to the floor at each
        step's end of the last advance, m (a view; needs has_seat)."""
        return self._states[:self._n_last, 12:14]

    @property
    def last_seat_velocities(self) -> np.ndarray:
        """(n, 2) velocities of the pelvis and the frame relative to the floor at each step's
        end of the last advance, m/s (a view; needs has_seat)."""
        return self._states[:self._n_last, 14:16]

    @property
    def heart_rate_hz(self) -> float:
        """Rate driving the heartbeat and diaphragm pulses now."""
        return self._heart_hz

    @property
    def last_displacements(self) -> np.ndarray:
        """(n, 6) relative displacements at the end of each step of the last advance (a view)."""
        return self._states[:self._n_last, :6]

    @property
    def last_velocities(self) -> np.ndarray:
        """(n, 6) relative velocities at the end of each step of the last advance (a view).

        With last_displacements, a long advance can be sampled at any of its steps.
        """
        return self._states[:self._n_last, 6:12]

    def reset(self) -> None:
        """Back to static equilibrium at rest relative to the seat; time and pulses restart."""
        self._work[:] = 0.0
        self._finite = True
        self._time = 0.0
        self._phase = 0.0
        self._n_last = 0
        self._on_stop = False
        self.end_stop_contacts = 0
        """Times the suspended frame ran onto an end stop since reset (step ends beyond the
        free travel after one within it)."""
        self.max_travel = 0.0
        """Largest excursion of the suspended frame from its rest since reset, m."""

    def is_finite(self) -> bool:
        """Whether the state and its derivative are finite (a diverged model is not)."""
        return self._finite

    def set_seat_frequency(self, f_hz: float | None) -> None:
        """Seat frequency for the heart-rate law (paper eq. 15); None: params.heart_rate_bpm."""
        self._seat_hz = None if f_hz is None else float(f_hz)
        self._heart_hz = (self.params.heart_rate_bpm / 60.0 if f_hz is None
                          else heart_rate_hz(float(f_hz)))

    def advance(self, seat_acc: np.ndarray) -> np.ndarray:
        """Advance n = (len - 1) / 2 steps; seat_acc at t, t + dt/2, ..., t + n dt (m/s^2).

        Returns (n, 6) absolute body accelerations at each step's end; valid until next call.
        """
        seat_acc = np.ascontiguousarray(seat_acc, dtype=np.float64)
        size = seat_acc.shape[0]
        if seat_acc.ndim != 1 or size % 2 != 1:
            raise ValueError('seat_acc must be 1-D with an odd length 2n + 1, '
                             f'got shape {seat_acc.shape}')
        n = size >> 1
        if n > self._acc.shape[0]:
            self._acc = np.zeros((n, self._outputs))
            self._states = np.zeros((n, self._work.shape[1]))
        self._advance(seat_acc, n)
        self._time += n * self._dt
        self._phase = (self._phase + self._heart_hz * self._dt * n) % PHASE_WRAP_BEATS
        self._n_last = n
        if self._travel:
            self._count_end_stops(self._states[:n, 13])
        return self._acc[:n, :6]

    def _count_end_stops(self, frame: np.ndarray) -> None:
        travel = np.abs(frame)
        self.max_travel = max(self.max_travel, float(travel.max()))
        beyond = travel > self._travel
        if beyond.any():
            entries = beyond[1:] & ~beyond[:-1]
            self.end_stop_contacts += int(entries.sum()) + int(beyond[0] and not self._on_stop)
        self._on_stop = bool(beyond[-1])

    @property
    def state(self) -> SimState:
        return SimState(self._time, tuple(self._state), tuple(self._rel_acc), self._phase,
                        self._seat_hz)

    def restore(self, state: SimState) -> None:
        """Put back a snapshot taken from a simulator with the same parameters."""
        self._time = state.time
        self._state[:] = state.x
        self._rel_acc[:] = state.relative_acceleration
        self._finite = bool(np.isfinite(self._state).all() and np.isfinite(self._rel_acc).all())
        self._phase = state.heart_phase_beats
        self.set_seat_frequency(state.seat_hz)

    def copy(self) -> 'Simulator':
        """An independent simulator in the same state."""
        other = Simulator.__new__(Simulator)
        other.__dict__.update(self.__dict__)
        other._work = self._work.copy()
        other._state, other._rel_acc = other._work[STATE_ROW], other._work[0, 6:12]
        other._acc, other._states = self._acc.copy(), self._states.copy()
        other._advance = getattr(other, self._advance.__name__)
        return other

    def _advance_numba(self, seat_acc: np.ndarray, n: int) -> None:
        self._finite = self._kernel(self._work, seat_acc, self._phase, self._heart_hz, self._dt,
                                    self._method, self._packed.q, self._packed.anchor,
                                    self._acc, self._states)

    def _advance_python(self, seat_acc: np.ndarray, n: int) -> None:
        packed, dt, hz = self._packed, self._dt, self._heart_hz
        c = TABLEAUX[self.integration.method].c
        x = [float(v) for v in self._state]
        seat = [float(a) for a in seat_acc]
        k1 = state_derivative(packed, x, seat[0], self._phase, hz)
        for s in range(n):
            phase = self._phase + hz * dt * s

            def f(xs, stage, s=s, phase=phase):
                return state_derivative(packed, xs, seat[2 * s + int(2 * c[stage])],
                                        phase + hz * dt * c[stage], hz)
            x = rk_step(self.integration.method, f, x, dt, k1)
            k1 = state_derivative(packed, x, seat[2 * s + 2], phase + hz * dt, hz)
            self._acc[s] = _absolute(k1, seat[2 * s + 2], self._outputs)
            self._states[s] = x
        self._state[:] = x
        self._rel_acc[:] = k1[6:12]
        self._finite = all(math.isfinite(v) for v in x + k1)


def _absolute(derivative: list[float], base: float, outputs: int) -> list[float]:
    """The absolute accelerations kernels.advance writes for one step end: the bodies', and
    with a seat (8 outputs) they ride the pelvis, then the pelvis's and the frame's."""
    if outputs == 6:
        return [a + base for a in derivative[6:12]]
    pelvis = derivative[14] + base
    return [a + pelvis for a in derivative[6:12]] + [pelvis, derivative[15] + base]
