"""Typed, validated parameters of the model and of its integration (SI units throughout).

Every constructor checks its values, so a parameter set that exists is a valid one, whether it
came from a preset, from the node's options or from code. Errors name the dotted key (as in the
YAML files) and the allowed range or choices.
"""

import math
from dataclasses import dataclass
from typing import Any

from seat_occupant_sim.model.topology import (
    BODY_NAMES, DIAPHRAGM_BODY, ELEMENT_NAMES, HEARTBEAT_BODY, THORAX_ANCHORS, element_joins)

FRICTION_MODELS = ('tanh', 'karnopp', 'signum')
PULSE_SHAPES = ('half_sine', 'haversine', 'triangle', 'rectangle')
METHODS = ('rk4', 'rkgill')

V_EPS_RANGE = (1e-7, 0.1)          # m/s
STICK_TAU_RANGE = (1e-4, 1.0)      # s
HEART_RATE_RANGE = (30.0, 220.0)   # beats/min
DT_RANGE = (1e-6, 1e-2)            # s
COEFFICIENT_MAX = 1e12             # any K or C beyond this is a unit mistake
MASS_RANGE = (1e-6, 1e3)           # kg
FORCE_MAX = 1e5                    # N


class ParameterError(ValueError):
    """A parameter value refused; the message names the key and what is allowed."""


def check_number(key: str, value: Any, low: float, high: float, unit: str = '') -> float:
    """Return value as float if it is a real finite number within [low, high], else refuse."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{key}: must be of type float (a number within [{low:g}, '
                             f'{high:g}]{" " + unit if unit else ""}), got {type(value).__name__} '
                             f'{value!r}')
    value = float(value)
    if not math.isfinite(value) or not low <= value <= high:
        finite = 'a finite number ' if not math.isfinite(value) else ''
        raise ParameterError(f'{key}: must be {finite}within [{low:g}, {high:g}]'
                             f'{" " + unit if unit else ""}, got {value!r}')
    return value


def check_choice(key: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return value if it is one of the choices, else refuse."""
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f'{key}: must be one of {", ".join(choices)}; got {value!r}')
    return value


def check_bool(key: str, value: Any) -> bool:
    """Return value if it is a bool (not 0/1, not 'true'), else refuse."""
    if not isinstance(value, bool):
        raise ParameterError(f'{key}: must be of type bool (true or false), got '
                             f'{type(value).__name__} {value!r}')
    return value


@dataclass(frozen=True)
class Body:
    """A rigid body of the model; moves vertically only."""

    name: str
    mass: float  # kg

    def __post_init__(self):
        check_choice('bodies', self.name, BODY_NAMES)
        object.__setattr__(self, 'mass', check_number(f'masses_kg.{self.name}', self.mass,
                                                      *MASS_RANGE, 'kg'))


@dataclass(frozen=True)
class Element:
    """Spring and dashpot joining body a to body b (b = PELVIS: the seat).

    Force on a, with d = y_a - y_b: -(K1 d + K3 d^3 + C1 d' + C3 d'^3); b gets the opposite.
    Units: k1 N/m, k3 N/m^3, c1 N s/m, c3 N s^3/m^3. ``a`` and ``b`` are body indices.
    """

    name: str
    a: int
    b: int
    k1: float
    k3: float
    c1: float
    c3: float

    def __post_init__(self):
        check_choice('elements', self.name, ELEMENT_NAMES)
        units = {'k1': 'N/m', 'k3': 'N/m^3', 'c1': 'N s/m', 'c3': 'N s^3/m^3'}
        for field, unit in units.items():
            value = check_number(f'elements.{self.name}.{field}', getattr(self, field),
                                 0.0, COEFFICIENT_MAX, unit)
            object.__setattr__(self, field, value)

    @property
    def is_linear(self) -> bool:
        return self.k3 == 0.0 and self.c3 == 0.0


@dataclass(frozen=True)
class Friction:
    """Coulomb friction between back and torso: magnitude (N) and the law that makes it steppable.

    ``v_eps`` is the tanh velocity scale and the Karnopp stick band half-width (m/s);
    ``stick_tau`` (s) is the Karnopp time constant that drives the residual slip of a stuck
    contact to zero, so it cannot creep.
    """

    force: float = 0.0
    model: str = 'karnopp'
    v_eps: float = 3.048e-4
    stick_tau: float = 0.01

    def __post_init__(self):
        object.__setattr__(self, 'force', check_number('friction.force_n', self.force,
                                                       0.0, FORCE_MAX, 'N'))
        check_choice('model.friction_model', self.model, FRICTION_MODELS)
        object.__setattr__(self, 'v_eps', check_number('model.friction_v_eps', self.v_eps,
                                                       *V_EPS_RANGE, 'm/s'))
        object.__setattr__(self, 'stick_tau', check_number(
            'model.friction_stick_tau', self.stick_tau, *STICK_TAU_RANGE, 's'))


@dataclass(frozen=True)
class PulseForce:
    """An active force on one body: a pulse once every ``period_beats`` heartbeats.

    Peak (N) = peak_base + peak_per_hz * (the pulse's own frequency, heart rate / period_beats);
    the pulse lasts ``duration_beats`` heart periods, starting at each period's beginning.
    """

    name: str
    body: int
    period_beats: float
    duration_beats: float
    peak_base: float
    peak_per_hz: float
    enabled: bool = True
    shape: str = 'half_sine'

    def __post_init__(self):
        key = self.name
        if self.body not in (HEARTBEAT_BODY, DIAPHRAGM_BODY):
            raise ParameterError(f'{key}.body: must be the thorax or the diaphragm')
        check_number(f'{key}.period_beats', self.period_beats, 1.0, 2.0, 'heart periods')
        object.__setattr__(self, 'duration_beats', check_number(
            f'{key}.duration_heart_periods', self.duration_beats, 1e-3, self.period_beats,
            'heart periods'))
        object.__setattr__(self, 'peak_base', check_number(f'{key}.peak_base_n', self.peak_base,
                                                           0.0, FORCE_MAX, 'N'))
        object.__setattr__(self, 'peak_per_hz', check_number(
            f'{key}.peak_per_hz_n', self.peak_per_hz, 0.0, FORCE_MAX, 'N/Hz'))
        check_bool(f'model.{key}.enabled', self.enabled)
        check_choice(f'model.{key}.shape', self.shape, PULSE_SHAPES)

    def peak(self, heart_hz: float) -> float:
        """Peak force (N) at this heart rate."""
        return self.peak_base + self.peak_per_hz * heart_hz / self.period_beats


SEAT_COEFFICIENT_KEYS = {'k1': 'N/m', 'k3': 'N/m^3', 'c1': 'N s/m', 'c3': 'N s^3/m^3'}
TRAVEL_RANGE = (1e-3, 0.5)         # m, a suspension's free travel either side of its rest


@dataclass(frozen=True)
class SpringDamper:
    """A stiffening spring and damper of the seat: force -(K1 d + K3 d^3 + C1 d' + C3 d'^3)
    on its upper end, d its compression's opposite (upper minus lower end, from rest)."""

    key: str
    k1: float
    k3: float = 0.0
    c1: float = 0.0
    c3: float = 0.0

    def __post_init__(self):
        for field, unit in SEAT_COEFFICIENT_KEYS.items():
            object.__setattr__(self, field, check_number(f'{self.key}.{field}',
                                                         getattr(self, field), 0.0,
                                                         COEFFICIENT_MAX, unit))


@dataclass(frozen=True)
class SeatParams:
    """The seat under the pelvis (``input.mounting: floor``): the pelvis's mass on a cushion,
    and for a suspension seat a suspended frame (mass, spring, damper, end stops) under it.

    Without a suspension (frame_mass 0) the cushion sits on the floor. The end stops are a
    spring ``stop_k`` (and damper ``stop_c``, while engaged) that act beyond +/- free_travel of
    the frame from its rest.
    """

    name: str
    pelvis_mass: float                       # kg
    cushion: SpringDamper
    frame_mass: float = 0.0                  # kg, 0: no suspension
    suspension: SpringDamper | None = None
    stop_k: float = 0.0                      # N/m
    stop_c: float = 0.0                      # N s/m
    free_travel: float = 0.05                # m

    def __post_init__(self):
        object.__setattr__(self, 'pelvis_mass', check_number(
            'seat.pelvis_mass_kg', self.pelvis_mass, *MASS_RANGE, 'kg'))
        if self.cushion.k1 <= 0.0:
            raise ParameterError('seat.cushion.k1: must be above 0 N/m (a seat without '
                                 'stiffness does not carry the occupant)')
        object.__setattr__(self, 'frame_mass', check_number(
            'seat.frame_mass_kg', self.frame_mass, 0.0, MASS_RANGE[1], 'kg'))
        if self.frame_mass > 0.0:
            if self.suspension is None or self.suspension.k1 <= 0.0:
                raise ParameterError('seat.suspension.k1: a suspended frame needs a spring '
                                     'above 0 N/m')
            if 0.0 < self.frame_mass < MASS_RANGE[0]:
                raise ParameterError(f'seat.frame_mass_kg: 0 (no suspension) or at least '
                                     f'{MASS_RANGE[0]:g} kg')
        elif self.suspension is not None:
            raise ParameterError('seat.suspension: needs seat.frame_mass_kg above 0')
        object.__setattr__(self, 'stop_k', check_number('seat.end_stop.k1', self.stop_k, 0.0,
                                                        COEFFICIENT_MAX, 'N/m'))
        object.__setattr__(self, 'stop_c', check_number('seat.end_stop.c1', self.stop_c, 0.0,
                                                        COEFFICIENT_MAX, 'N s/m'))
        object.__setattr__(self, 'free_travel', check_number(
            'seat.free_travel_m', self.free_travel, *TRAVEL_RANGE, 'm'))

    @property
    def suspended(self) -> bool:
        return self.frame_mass > 0.0

    @property
    def is_linear(self) -> bool:
        """No cubic term and no end stop (the stops engage beyond free travel)."""
        parts = [self.cushion] + ([self.suspension] if self.suspended else [])
        return all(p.k3 == 0.0 and p.c3 == 0.0 for p in parts) and (
            not self.suspended or self.stop_k == 0.0)


@dataclass(frozen=True)
class ModelParams:
    """A complete parameter set of the seated-occupant model."""

    name: str
    bodies: tuple[Body, ...]
    elements: tuple[Element, ...]
    friction: Friction
    heartbeat: PulseForce
    diaphragm: PulseForce
    thorax_anchor: str = 'torso'
    heart_rate_bpm: float = 75.0
    description: str = ''
    seat: SeatParams | None = None   # None: the input is the seat surface (input.mounting seat)

    def __post_init__(self):
        if tuple(b.name for b in self.bodies) != BODY_NAMES:
            raise ParameterError(f'masses_kg: need exactly {", ".join(BODY_NAMES)} in this order')
        if tuple(e.name for e in self.elements) != ELEMENT_NAMES:
            raise ParameterError(f'elements: need exactly {", ".join(ELEMENT_NAMES)} in this '
                                 'order')
        check_choice('model.thorax_anchor', self.thorax_anchor, THORAX_ANCHORS)
        for element in self.elements:
            if (element.a, element.b) != element_joins(element.name, self.thorax_anchor):
                raise ParameterError(f'elements.{element.name}: joins bodies '
                                     f'{(element.a, element.b)}, the topology says '
                                     f'{element_joins(element.name, self.thorax_anchor)}')
        if self.heartbeat.body != HEARTBEAT_BODY or self.diaphragm.body != DIAPHRAGM_BODY:
            raise ParameterError('heartbeat acts on the thorax, diaphragm on the diaphragm')
        object.__setattr__(self, 'heart_rate_bpm', check_number(
            'model.heart_rate_bpm', self.heart_rate_bpm, *HEART_RATE_RANGE, 'beats/min'))

    @property
    def masses(self) -> tuple[float, ...]:
        return tuple(b.mass for b in self.bodies)

    @property
    def is_linear(self) -> bool:
        """True when no cubic term and no friction: the exact frequency response applies."""
        return all(e.is_linear for e in self.elements) and self.friction.force == 0.0


@dataclass(frozen=True)
class IntegrationParams:
    """Fixed-step integration: 'rk4' (classical) or 'rkgill' (the paper's), step dt in s."""

    method: str = 'rk4'
    dt: float = 1e-4

    def __post_init__(self):
        check_choice('integration.method', self.method, METHODS)
        object.__setattr__(self, 'dt', check_number('integration.dt', self.dt, *DT_RANGE, 's'))
