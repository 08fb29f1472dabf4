"""The paper's experiment: sinusoidal seat motion at G g, each frequency from rest to steady state.

Per frequency f the seat moves as z = G g / (2 pi f)^2 sin(2 pi f t), so its acceleration is
-G g sin(2 pi f t). The step is dt or a little less, so that one seat period is a whole number
of steps: every cycle is then sampled at the same phases, cycles can be compared sample by
sample and the fundamental falls exactly on a DFT bin.

Start: static equilibrium, at rest relative to the seat (Simulator.reset()). Steady-state
criterion (the paper stopped "when the displacement of the head reached steady state"): the
absolute head displacement over a cycle repeats the previous cycle's, sample by sample, to
STEADY_TOL of its peak, for STEADY_HOLD cycles in a row (give up after max_settle_s, flagged).
At 1e-7 the ARs are within 5e-5 of fully settled ones: the slowest transient is the overdamped
visceral column (about -3 1/s), which the head feels only weakly.
With heartbeat or diaphragm forces on the response is quasi-periodic (their period, two heart
beats, is not a multiple of the seat's), so the head never repeats exactly; with signum friction
it chatters at the step rate and never repeats exactly either. The settling time is then taken
from a twin (the same model with those forces off and karnopp for signum: the law signum
converges to), the model itself is run that long, and the ratios are taken over the smallest
whole number of seat cycles covering one full period of the forces (two beats). Forces off:
over the one cycle after the criterion is met. The ratios come from the bodies' velocities
(ratios.py), which converge with dt for every friction law.

With a seat under the pelvis (params.seat, input.mounting floor) the sinusoid moves the floor:
the ARs are then relative to the seat surface (the pelvis), as the paper defines them, and the
same definitions relative to the floor are kept beside them for the seat surface (the seat's
transmissibility with the occupant on it) and the bodies. The steady-state criterion then
watches the head relative to the seat surface plus the floor's displacement: the seat's own
transient drives the head, so it shows there.
"""

import math
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, replace
from types import ModuleType

import numpy as np

from seat_occupant_sim.contract import GRAVITY_M_S2 as G_STANDARD
from seat_occupant_sim.model.aot import sweep_kernels
from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS, heart_rate_hz
from seat_occupant_sim.model.friction import warn_about_friction
from seat_occupant_sim.model.integrators import METHOD_CODES, SEAT_STATES, WORK_SHAPE
from seat_occupant_sim.model.packing import pack
from seat_occupant_sim.model.params import IntegrationParams, ModelParams
from seat_occupant_sim.model.ratios import (
    RATIO_DEFINITIONS, fundamental_ratio, peak_ratio, rms_ratio, velocity_acceleration)

STEADY_TOL = 1e-7
STEADY_HOLD = 2
MAX_SETTLE_S = 60.0
MIN_STEPS_PER_CYCLE = 20
FREQUENCY_RANGE = (0.1, 1000.0)  # Hz
G_RANGE = (1e-3, 20.0)           # multiples of g


class SteadyStateWarning(UserWarning):
    """A frequency did not meet the steady-state criterion within max_settle_s."""


@dataclass(frozen=True)
class SteadyResponse:
    """One frequency at steady state: the measured window and how it was reached."""

    frequency_hz: float
    dt: float                 # step used, s (<= integration.dt, whole steps per cycle)
    settle_cycles: int
    converged: bool
    window_cycles: int
    seat_acc: np.ndarray      # (n,) absolute seat acceleration at each step end of the window
    body_acc: np.ndarray      # (n, 6) absolute body accelerations at the same instants
    seat_vel: np.ndarray      # (n + 1,) absolute seat velocity at the window start and those
    body_vel: np.ndarray      # (n + 1, 6) absolute body velocities, ditto: the ARs' source
    surface_vel: np.ndarray | None = None   # (n + 1,) with a seat: the seat surface's, ditto
    #                                         (seat_acc and seat_vel are then the floor's)

    @property
    def settle_time_s(self) -> float:
        return self.settle_cycles / self.frequency_hz


@dataclass(frozen=True)
class SweepResult:
    """ARs per frequency (rows) and body (columns, BODY_NAMES order) in every definition."""

    frequency_hz: np.ndarray
    peak: np.ndarray
    fundamental: np.ndarray
    phase_deg: np.ndarray
    rms: np.ndarray
    settle_time_s: np.ndarray
    converged: np.ndarray
    ratio: str
    g: float
    # with a seat under the pelvis: (n_freq, 7) the seat surface, then the bodies, over the
    # floor, in each definition (the ARs above are over the seat surface); else None
    floor_peak: np.ndarray | None = None
    floor_fundamental: np.ndarray | None = None
    floor_phase_deg: np.ndarray | None = None
    floor_rms: np.ndarray | None = None

    @property
    def ratios(self) -> np.ndarray:
        """(n_freq, 6) ARs in the definition asked for (``ratio``)."""
        return getattr(self, self.ratio)

    @property
    def floor_ratios(self) -> np.ndarray | None:
        """(n_freq, 7) the seat surface and the bodies over the floor in that definition
        (None without a seat)."""
        return getattr(self, f'floor_{self.ratio}')

    @property
    def definition(self) -> str:
        return f'{self.ratio}: {RATIO_DEFINITIONS[self.ratio]}'


def steps_per_cycle(f_hz: float, dt: float) -> int:
    """Fewest whole steps per seat period with a step no longer than dt."""
    steps = 1.0 / (f_hz * dt)
    return max(1, math.ceil(steps - 1e-9 * steps))


def _forces_on(params: ModelParams) -> bool:
    return params.heartbeat.enabled or params.diaphragm.enabled


def without_forces(params: ModelParams) -> ModelParams:
    """The same model with heartbeat and diaphragm forces off."""
    return replace(params, heartbeat=replace(params.heartbeat, enabled=False),
                   diaphragm=replace(params.diaphragm, enabled=False))


def settling_twin(params: ModelParams) -> ModelParams:
    """The model whose head does repeat cycle after cycle: forces off, and karnopp in place of
    signum (whose chatter never repeats exactly, and whose motion converges to karnopp's)."""
    twin = without_forces(params)
    if twin.friction.model == 'signum':
        twin = replace(twin, friction=replace(twin.friction, model='karnopp'))
    return twin


def steady_response(params: ModelParams, integration: IntegrationParams, f_hz: float,
                    g: float = 1.0, tol: float = STEADY_TOL,
                    max_settle_s: float = MAX_SETTLE_S,
                    kernels: ModuleType | None = None) -> SteadyResponse:
    """Run one frequency from rest to steady state and record the measurement window.

    ``kernels``: the compiled module to run (aot.sweep_kernels() when None).
    """
    if kernels is None:
        kernels = sweep_kernels()
    if not (FREQUENCY_RANGE[0] <= f_hz <= FREQUENCY_RANGE[1]):
        raise ValueError(f'frequency must be within {FREQUENCY_RANGE} Hz, got {f_hz!r}')
    if not (G_RANGE[0] <= g <= G_RANGE[1]):
        raise ValueError(f'g must be within {G_RANGE} (multiples of 9.80665 m/s^2), got {g!r}')
    n = steps_per_cycle(f_hz, integration.dt)
    if n < MIN_STEPS_PER_CYCLE:
        raise ValueError(f'{f_hz} Hz needs at least {MIN_STEPS_PER_CYCLE} steps per cycle: '
                         f'integration.dt must be <= {1 / (MIN_STEPS_PER_CYCLE * f_hz):.3g} s')
    dt = 1.0 / (f_hz * n)
    omega = 2.0 * math.pi * f_hz
    amplitude = g * G_STANDARD
    seat_cycle = -amplitude * np.sin(omega * dt * 0.5 * np.arange(2 * n + 1))
    seat_disp = amplitude / omega ** 2 * np.sin(omega * dt * np.arange(1, n + 1))
    heart_hz = heart_rate_hz(f_hz)
    method = METHOD_CODES[integration.method]
    on_seat = params.seat is not None
    work = np.zeros((WORK_SHAPE[0], SEAT_STATES) if on_seat else WORK_SHAPE)
    # settling needs only the head's displacement: no accelerations, one state entry
    acc, disp, head_prev = np.zeros((n, 0)), np.zeros((n, 1)), np.zeros(n)

    def settle(model: ModelParams, fixed_cycles: int) -> tuple[int, bool]:
        packed = pack(model)
        work[:] = 0.0
        head_prev[:] = 0.0
        return kernels.settle_periodic(
            work, seat_cycle, seat_disp, heart_hz, dt, method, packed.q, packed.anchor, acc,
            disp, head_prev, tol, STEADY_HOLD, math.ceil(max_settle_s * f_hz), fixed_cycles)

    twin = settling_twin(params)
    if twin != params:
        cycles, converged = settle(twin, -1)
        settle(params, cycles)
    else:
        cycles, converged = settle(params, -1)
    window = max(1, math.ceil(PHASE_WRAP_BEATS / heart_hz * f_hz - 1e-9)) \
        if _forces_on(params) else 1
    seat = np.concatenate([np.tile(seat_cycle[:-1], window), seat_cycle[-1:]])
    states = work.shape[1]
    body_acc = np.zeros((n * window, 8 if on_seat else 6))   # with a seat: and pelvis, frame
    body_state = np.zeros((n * window, states))
    packed = pack(params)
    phase0 = math.fmod(heart_hz * dt * n * cycles, PHASE_WRAP_BEATS)
    start = work[5].copy()
    kernels.advance(work, seat, phase0, heart_hz, dt, method, packed.q, packed.anchor, body_acc,
                    body_state)
    seat_vel = amplitude / omega * np.cos(omega * dt * np.arange(n * window + 1))
    states_vel = np.vstack([start, body_state])
    surface_vel = states_vel[:, 14] + seat_vel if on_seat else None   # the pelvis's u_p'
    ride = seat_vel if surface_vel is None else surface_vel
    body_vel = states_vel[:, 6:12] + ride[:, None]
    return SteadyResponse(f_hz, dt, cycles, bool(converged), window, seat[2::2].copy(),
                          body_acc[:, :6], seat_vel, body_vel, surface_vel)


def run_sweep(params: ModelParams, integration: IntegrationParams, freqs_hz: Sequence[float],
              g: float = 1.0, ratio: str = 'peak',
              progress: Callable[[int, int], None] | None = None, tol: float = STEADY_TOL,
              max_settle_s: float = MAX_SETTLE_S, workers: int = 1,
              kernels: ModuleType | None = None) -> SweepResult:
    """The paper's experiment over freqs_hz at g (multiples of 9.80665 m/s^2).

    progress(done, total) is called after each frequency. ``ratio`` picks what ``.ratios``
    returns; all definitions are computed. workers > 1 runs frequencies on that many threads
    (the kernels, AOT and JIT, release the GIL); the results do not depend on it.
    ``kernels``: as for steady_response.
    """
    if ratio not in RATIO_DEFINITIONS:
        raise ValueError(f'ratio must be one of {", ".join(RATIO_DEFINITIONS)}, got {ratio!r}')
    warn_about_friction(params, integration)
    freqs = np.asarray(freqs_hz, dtype=np.float64).reshape(-1)
    shape = (freqs.size, 6)
    peak, fundamental, phase, rms = (np.zeros(shape) for _ in range(4))
    floor = [np.zeros((freqs.size, 7)) for _ in range(4)] if params.seat is not None else None
    settle_time, converged = np.zeros(freqs.size), np.zeros(freqs.size, dtype=bool)
    kernels = kernels or sweep_kernels()
    args = (params, integration, g, tol, max_settle_s, kernels)
    with ThreadPoolExecutor(max(1, workers)) as pool:
        # longest first (lowest frequencies settle longest), so workers finish together
        jobs = {pool.submit(measure_frequency, float(freqs[i]), *args): i
                for i in np.argsort(freqs)}
        for done, job in enumerate(as_completed(jobs), start=1):
            i = jobs[job]
            (peak[i], fundamental[i], phase[i], rms[i], settle_time[i], converged[i],
             over_floor) = job.result()
            if floor is not None:
                for table, values in zip(floor, over_floor):
                    table[i] = values
            if progress is not None:
                progress(done, freqs.size)
    if not converged.all():
        warnings.warn(f'no steady state within {max_settle_s} s at '
                      f'{", ".join(f"{f:g}" for f in freqs[~converged])} Hz; their ARs are '
                      'from the last cycles run', SteadyStateWarning, stacklevel=2)
    return SweepResult(freqs, peak, fundamental, phase, rms, settle_time, converged, ratio, g,
                       *(floor or ()))


def measure_frequency(f_hz: float, params: ModelParams, integration: IntegrationParams,
                      g: float, tol: float, max_settle_s: float, kernels: ModuleType) -> tuple:
    """One frequency of run_sweep: (peak, fundamental, phase_deg, rms, settle_time_s,
    converged, over the floor: None, or with a seat (peak, fundamental, phase_deg, rms) of
    the seat surface and the bodies)."""
    response = steady_response(params, integration, f_hz, g, tol, max_settle_s, kernels)
    cycles = response.window_cycles
    body_acc = velocity_acceleration(response.body_vel, cycles, 1.0 / f_hz)
    floor_acc = velocity_acceleration(response.seat_vel, cycles, 1.0 / f_hz)
    over_floor = None
    if response.surface_vel is None:
        seat_acc = floor_acc
    else:
        seat_acc = velocity_acceleration(response.surface_vel, cycles, 1.0 / f_hz)
        over_floor = _ratios(np.column_stack((seat_acc, body_acc)), floor_acc, cycles)
    peak, fundamental, phase, rms = _ratios(body_acc, seat_acc, cycles)
    return (peak, fundamental, phase, rms, response.settle_time_s, response.converged,
            over_floor)


def _ratios(acc: np.ndarray, reference: np.ndarray, cycles: int) -> tuple:
    """(peak, fundamental, phase_deg, rms) of the columns of ``acc`` over ``reference``."""
    fundamental, phase = fundamental_ratio(acc, reference, cycles)
    return peak_ratio(acc, reference), fundamental, phase, rms_ratio(acc, reference)
