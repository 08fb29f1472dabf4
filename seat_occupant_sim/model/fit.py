"""A preset fitted to a seat-to-head transmissibility: ISO 5982's curve or a laboratory's data.

Biodynamics fits lumped models to the standard's idealised curves or to measurements; here the
free parameters are scale factors on the stiffness (k1 and k3 together) and the damping (c1 and
c3 together) of chosen elements or groups, so the masses, the topology and each element's own
nonlinearity (k3 / k1, c3 / c1) stay the start preset's. The fit runs on the model linearised about
equilibrium (linear.linearised_response): exact for small motion and cheap enough for an
optimiser; a nonlinear sweep at the target's amplitude then says whether the full model still
follows it (check_nonlinear).

Bounds, FACTOR_BOUNDS: an order of magnitude either way of the paper's value. Muksian & Nash
bracket their own damping by 1.5 (the "High C" set), too narrow to reach ISO 5982; the lumped
seated-human models fitted to the standard or to measured data since then (reviewed by Liang &
Chiang 2006, Int. J. Ind. Ergonomics 36) put spine and visceral stiffness and damping more than
an order of magnitude apart from one another, so the bounds span such values without letting an
element vanish or turn rigid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from seat_occupant_sim.model import iso5982
from seat_occupant_sim.model.experiment import G_STANDARD, run_sweep, without_forces
from seat_occupant_sim.model.linear import linearised_response
from seat_occupant_sim.model.params import IntegrationParams, ModelParams, ParameterError
from seat_occupant_sim.model.topology import BODY_NAMES, ELEMENT_NAMES

HEAD = BODY_NAMES.index('head')
SPINE = ('cervical_spine', 'thoracolumbar_spine', 'costovertebral')
VISCERA = tuple(name for name in ELEMENT_NAMES if name not in SPINE)
GROUPS = {**{name: (name,) for name in ELEMENT_NAMES},
          'spine': SPINE, 'viscera': VISCERA, 'all': ELEMENT_NAMES}
QUANTITIES = {'k': ('k1', 'k3'), 'c': ('c1', 'c3')}
DEFAULT_FREE = 'cervical_spine,thoracolumbar_spine,viscera'
FACTOR_BOUNDS = (0.1, 10.0)
PHASE_WEIGHT = 1.0          # a radian of phase error weighs as much as 100 % of modulus error
# Least squares on a resonant model has local minima: STARTS starts, the first at the start
# preset, the others' factors drawn from [1/START_SPREAD, START_SPREAD] with a fixed seed (the
# same command gives the same preset).
STARTS = 8
START_SPREAD = 3.0
START_SEED = 5982
# A factor whose residual sensitivity is below UNIDENTIFIABLE of the largest does not change
# the curve: it stays at 1 and is named. The finite-difference sensitivity of an element with
# no effect is rounding noise of the linear solve, which depends on the machine's BLAS; the
# threshold sits well above that noise and well below the real factors (docs/performance.md).
UNIDENTIFIABLE = 1e-4
TARGET_POINTS = 200         # log-spaced over the band, plus the check's frequencies
SIGNIFICANT_DIGITS = 7
CHECK_FREQS_HZ = (0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0,
                  12.5, 16.0, 20.0)   # one-third-octave centres
DEFAULT_AMPLITUDE = 1.0     # m/s^2 rms: a moderate magnitude; give the target's own if known


@dataclass(frozen=True)
class FitTarget:
    """Seat-to-head transmissibility to fit: modulus, phase (deg, head relative to seat) or
    None, at frequencies spanning ``band_hz``; ``amplitude`` (m/s^2 rms) for the nonlinear
    check."""

    name: str
    frequency_hz: np.ndarray
    modulus: np.ndarray
    phase_deg: np.ndarray | None
    amplitude: float = DEFAULT_AMPLITUDE

    @property
    def band_hz(self) -> tuple[float, float]:
        return float(self.frequency_hz[0]), float(self.frequency_hz[-1])

    def modulus_at(self, freqs_hz) -> np.ndarray:
        """The target's modulus at ``freqs_hz`` within its band (log-log interpolation)."""
        return np.exp(np.interp(np.log(freqs_hz), np.log(self.frequency_hz),
                                np.log(self.modulus)))


def iso5982_target(amplitude: float = DEFAULT_AMPLITUDE) -> FitTarget:
    """ISO 5982:2001's idealised seated curve, modulus and phase, over its band."""
    f = np.union1d(iso5982.band_frequencies(TARGET_POINTS), CHECK_FREQS_HZ)
    h = iso5982.seat_to_head(f)
    return FitTarget('iso5982', f, np.abs(h), np.degrees(np.angle(h)), amplitude)


def measured_target(name: str, frequency_hz, modulus, phase_deg=None,
                    amplitude: float = DEFAULT_AMPLITUDE) -> FitTarget:
    """A target from measured points (any order); ParameterError for values that cannot be
    one."""
    f, modulus = np.asarray(frequency_hz, float), np.asarray(modulus, float)
    phase = None if phase_deg is None else np.asarray(phase_deg, float)
    order = np.argsort(f, kind='stable')
    if len(f) < 2 or any(not np.all(np.isfinite(v)) for v in (f, modulus, phase)
                         if v is not None):
        raise ParameterError(f'{name}: need at least two points of finite numbers')
    f, modulus = f[order], modulus[order]
    if not (f[0] > 0 and np.all(np.diff(f) > 0) and np.all(modulus > 0)):
        raise ParameterError(f'{name}: frequencies must be > 0 Hz and distinct, moduli > 0')
    return FitTarget(name, f, modulus, None if phase is None else phase[order], amplitude)


@dataclass(frozen=True)
class Factor:
    """One free scale factor: stiffness ('k') or damping ('c') of a group of elements."""

    quantity: str
    group: str

    @property
    def name(self) -> str:
        return f'{self.quantity}.{self.group}'

    @property
    def elements(self) -> tuple[str, ...]:
        return GROUPS[self.group]


def parse_free(text: str) -> tuple[Factor, ...]:
    """'GROUP[,GROUP...]', each GROUP an element name, spine, viscera or all, optionally
    prefixed k. or c. (stiffness or damping only; without a prefix both are free)."""
    factors = []
    for item in (part.strip() for part in text.split(',')):
        quantity, _, group = item.rpartition('.')
        if group not in GROUPS or quantity not in ('', *QUANTITIES):
            raise ParameterError(f'--free: {item!r} is not [k.|c.]GROUP with GROUP one of '
                                 f'{", ".join(GROUPS)}')
        factors += [Factor(q, group) for q in ((quantity,) if quantity else QUANTITIES)]
    taken: dict[tuple[str, str], str] = {}
    for factor in factors:
        for element in factor.elements:
            other = taken.setdefault((factor.quantity, element), factor.name)
            if other != factor.name:
                raise ParameterError(f'--free: {factor.name} and {other} both scale '
                                     f'{factor.quantity}.{element}')
    return tuple(factors)


def scaled(params: ModelParams, factors: tuple[Factor, ...], values) -> ModelParams:
    """``params`` with each factor's elements' stiffness or damping multiplied by its value."""
    elements = {e.name: e for e in params.elements}
    for factor, value in zip(factors, values):
        for name in factor.elements:
            element = elements[name]
            elements[name] = replace(element, **{field: getattr(element, field) * float(value)
                                                 for field in QUANTITIES[factor.quantity]})
    return replace(params, elements=tuple(elements[n] for n in ELEMENT_NAMES))


def rounded(params: ModelParams, digits: int = SIGNIFICANT_DIGITS) -> ModelParams:
    """Every element coefficient to ``digits`` significant digits: the values a preset file
    shows, so that the residual stated is the written preset's."""
    def short(value: float) -> float:
        return float(f'{value:.{digits}g}')
    return replace(params, elements=tuple(
        replace(e, **{f: short(getattr(e, f)) for f in ('k1', 'k3', 'c1', 'c3')})
        for e in params.elements))


@dataclass(frozen=True)
class CurveError:
    """A head transmissibility against the target: relative modulus error, phase error."""

    modulus_rms: float
    modulus_max: float
    phase_rms_deg: float | None
    phase_max_deg: float | None

    def as_dict(self) -> dict:
        return {k: (None if v is None else round(v, 6)) for k, v in self.__dict__.items()}


def curve_error(h: np.ndarray, target: FitTarget) -> CurveError:
    """Errors of the complex head response ``h`` at the target's frequencies."""
    relative = np.abs(h) / target.modulus - 1.0
    if target.phase_deg is None:
        return CurveError(_rms(relative), float(np.abs(relative).max()), None, None)
    phase = _phase_error_deg(h, target)
    return CurveError(_rms(relative), float(np.abs(relative).max()), _rms(phase),
                      float(np.abs(phase).max()))


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def _phase_error_deg(h: np.ndarray, target: FitTarget) -> np.ndarray:
    """Model phase minus target phase, wrapped to (-180, 180]."""
    return np.degrees(np.angle(h * np.exp(-1j * np.radians(target.phase_deg))))


@dataclass(frozen=True)
class FitResult:
    """The fitted model, its factors and how close it came; ``start`` for comparison."""

    params: ModelParams
    start: ModelParams
    target: FitTarget
    factors: dict[str, float]
    error: CurveError
    start_error: CurveError
    at_bound: tuple[str, ...]
    unidentifiable: tuple[str, ...]


def head_response(params: ModelParams, freqs_hz) -> np.ndarray:
    """Complex head/seat acceleration ratio of the linearised model."""
    return linearised_response(params, freqs_hz)[:, HEAD]


def fit(start: ModelParams, target: FitTarget, free: tuple[Factor, ...]) -> FitResult:
    """Least-squares fit of the factors (log scale, within FACTOR_BOUNDS) to the target's modulus
    (relative error) and phase where given; the best of STARTS starts. A target the model
    cannot reach ends with its residual, not an error."""
    from scipy.optimize import least_squares

    if not free:
        raise ParameterError('--free: nothing to fit')
    low, high = (math.log(b) for b in FACTOR_BOUNDS)

    def residual(x: np.ndarray) -> np.ndarray:
        h = head_response(scaled(start, free, np.exp(x)), target.frequency_hz)
        parts = [np.abs(h) / target.modulus - 1.0]
        if target.phase_deg is not None:
            parts.append(PHASE_WEIGHT * np.radians(_phase_error_deg(h, target)))
        return np.concatenate(parts)

    rng = np.random.default_rng(START_SEED)
    spread = math.log(START_SPREAD)
    starts = [np.zeros(len(free))] + [rng.uniform(-spread, spread, len(free))
                                      for _ in range(STARTS - 1)]
    runs = [least_squares(residual, np.clip(x0, low, high), bounds=(low, high))
            for x0 in starts]
    best = min(runs, key=lambda run: run.cost)
    sensitivity = np.linalg.norm(best.jac, axis=0)
    dead = sensitivity <= UNIDENTIFIABLE * max(sensitivity.max(), np.finfo(float).tiny)
    x = np.where(dead, 0.0, best.x)
    values = np.exp(x)
    params = rounded(scaled(start, free, values))
    names = [factor.name for factor in free]
    return FitResult(
        params, start, target, dict(zip(names, (float(v) for v in values))),
        curve_error(head_response(params, target.frequency_hz), target),
        curve_error(head_response(start, target.frequency_hz), target),
        tuple(n for n, v, d in zip(names, x, dead) if not d and min(v - low, high - v) < 1e-3),
        tuple(n for n, d in zip(names, dead) if d))


@dataclass(frozen=True)
class NonlinearCheck:
    """The full model's sweep at the target's amplitude beside its linearisation."""

    frequency_hz: np.ndarray
    nonlinear: np.ndarray        # |head / seat|, fundamental, heart forces off
    linearised: np.ndarray
    amplitude: float             # m/s^2 rms
    error: CurveError            # the nonlinear modulus against the target
    largest_difference: float    # max |nonlinear / linearised - 1|

    def as_dict(self) -> dict:
        return {'amplitude_m_s2_rms': self.amplitude,
                'frequencies_hz': [float(f) for f in self.frequency_hz],
                'modulus_rms': round(self.error.modulus_rms, 6),
                'modulus_max': round(self.error.modulus_max, 6),
                'largest_difference_from_linearised': round(self.largest_difference, 6)}


def check_nonlinear(params: ModelParams, integration: IntegrationParams, target: FitTarget,
                    workers: int = 1) -> NonlinearCheck:
    """The paper's sweep (fundamental AR, heart forces off: they are no part of a
    transmissibility) at one-third-octave frequencies of the target's band, sine of the
    target's rms amplitude."""
    low, high = target.band_hz
    freqs = np.array([f for f in CHECK_FREQS_HZ if low <= f <= high] or [low, high])
    g = target.amplitude * math.sqrt(2.0) / G_STANDARD
    sweep = run_sweep(without_forces(params), integration, freqs, g=g, ratio='fundamental',
                      workers=workers)
    nonlinear = sweep.fundamental[:, HEAD]
    linearised = np.abs(head_response(params, freqs))
    relative = nonlinear / target.modulus_at(freqs) - 1.0
    return NonlinearCheck(freqs, nonlinear, linearised, target.amplitude,
                          CurveError(_rms(relative), float(np.abs(relative).max()), None, None),
                          float(np.abs(nonlinear / linearised - 1.0).max()))
