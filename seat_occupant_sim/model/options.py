"""The model's options: one table the node, the CLI and config files all go through.

The node YAML's ``model.*`` section is a preset name plus modelling choices, ``integration.*``
the stepping. Each key is an Option (name, default, type, description, choices or range), so the
ROS node can declare one parameter per Option mechanically and every entry point refuses the
same bad values with the same message.
"""

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import yaml

from seat_occupant_sim.model.params import (
    DT_RANGE, FRICTION_MODELS, HEART_RATE_RANGE, METHODS, PULSE_SHAPES, STICK_TAU_RANGE,
    V_EPS_RANGE, Friction, IntegrationParams, ModelParams, ParameterError, PulseForce,
    check_bool, check_choice, check_number)
from seat_occupant_sim.model.presets import build_model, preset_names, read_preset
from seat_occupant_sim.model.seats import RIGID, load_seat, seat_names
from seat_occupant_sim.model.step import AUTO, resolve_step
from seat_occupant_sim.model.topology import THORAX_ANCHORS

SECTIONS = ('model', 'integration', 'seat', 'input')
MOUNTINGS = ('seat', 'floor')


@dataclass(frozen=True)
class Option:
    """One settable key: dotted name, default, Python type, what it does, what it allows."""

    name: str
    default: Any
    type: type
    description: str
    choices: tuple[str, ...] | None = None
    minimum: float | None = None
    maximum: float | None = None
    unit: str = ''

    def validate(self, value: Any) -> Any:
        """The value if allowed (ints accepted for floats), else ParameterError naming the key."""
        if self.choices is not None:
            return check_choice(self.name, value, self.choices)
        if self.type is bool:
            return check_bool(self.name, value)
        if self.type is float:
            return check_number(self.name, value, self.minimum, self.maximum, self.unit)
        if not isinstance(value, self.type):
            raise ParameterError(f'{self.name}: must be of type {self.type.__name__}, got '
                                 f'{type(value).__name__} {value!r}')
        return value


def _default(cls, name: str) -> Any:
    return next(f.default for f in fields(cls) if f.name == name)


MODEL_OPTIONS: tuple[Option, ...] = (
    Option('model.preset', 'muksian_nash_1974', str,
           'Parameter set: a preset of config/presets (masses, elements, friction, force laws)',
           choices=preset_names() or ('muksian_nash_1974',)),
    Option('model.friction_model', _default(Friction, 'model'), str,
           'Back-torso Coulomb friction law: karnopp (stick band, not stiff), tanh (smooth, '
           'stiff: needs dt below about 1.5e-5 s), signum (the paper, chatters)',
           choices=FRICTION_MODELS),
    Option('model.friction_v_eps', _default(Friction, 'v_eps'), float,
           'tanh velocity scale and karnopp stick band half-width, m/s',
           minimum=V_EPS_RANGE[0], maximum=V_EPS_RANGE[1], unit='m/s'),
    Option('model.friction_stick_tau', _default(Friction, 'stick_tau'), float,
           'karnopp: time constant pulling a stuck contact back to zero slip, s',
           minimum=STICK_TAU_RANGE[0], maximum=STICK_TAU_RANGE[1], unit='s'),
    Option('model.thorax_anchor', _default(ModelParams, 'thorax_anchor'), str,
           'Body the thoracic viscera column hangs from (the diagram is lost; docs/model.md)',
           choices=THORAX_ANCHORS),
    Option('model.heartbeat.enabled', _default(PulseForce, 'enabled'), bool,
           'Ballistocardiographic force on the thorax on/off'),
    Option('model.heartbeat.shape', _default(PulseForce, 'shape'), str,
           'Heartbeat pulse shape (1/8 of the heart period, once per beat)',
           choices=PULSE_SHAPES),
    Option('model.diaphragm.enabled', _default(PulseForce, 'enabled'), bool,
           'Diaphragm muscle force on the diaphragm on/off'),
    Option('model.diaphragm.shape', _default(PulseForce, 'shape'), str,
           'Diaphragm pulse shape (half the heart period, once per two beats)',
           choices=PULSE_SHAPES),
    Option('model.heart_rate_bpm', _default(ModelParams, 'heart_rate_bpm'), float,
           'Heart rate when the seat motion is not one sinusoid (live input), beats/min',
           minimum=HEART_RATE_RANGE[0], maximum=HEART_RATE_RANGE[1], unit='beats/min'),
    Option('input.mounting', 'seat', str,
           'Where the sensor is: seat (on the seat surface: its motion drives the occupant) '
           'or floor (the seat\'s base: the seat.preset carries the occupant, and the seat '
           'surface is the pelvis on it)', choices=MOUNTINGS),
    Option('seat.preset', RIGID, str,
           'The seat under the pelvis with input.mounting floor: rigid (the floor is the seat '
           'surface) or a seat of config/seats (a cushion, a suspension seat with end stops) or '
           'a seat .yaml file', choices=seat_names()),
    Option('integration.method', _default(IntegrationParams, 'method'), str,
           'Fixed-step scheme: rk4 (classical) or rkgill (Runge-Kutta-Gill, the paper\'s)',
           choices=METHODS),
    Option('integration.dt', AUTO, float,
           'Integration step, s; 0 = auto: 1e-4 s where the friction law allows it (karnopp; '
           'moves the paper\'s ARs by < 1e-4 against 1e-5 s), else the largest whole fraction '
           'of 1e-4 s within 0.9 of its limit (tanh: 1.25e-5 s of 1.49e-5 s, signum: 9.09e-6 s '
           'of 1.06e-5 s); the same in the node and offline. The sweep shortens it to whole '
           'steps per seat period. An explicit step above the limit is refused',
           minimum=0.0, maximum=DT_RANGE[1], unit='s'),
    Option('integration.allow_unstable', False, bool,
           'Run an explicit integration.dt above the friction law\'s limit anyway (to show the '
           'chatter), and signum in the live node; every output then says its figures are '
           'meaningless'),
)
OPTIONS_BY_NAME = {o.name: o for o in MODEL_OPTIONS}
_BUILD_KEYWORDS = {
    'model.friction_model': 'friction_model', 'model.friction_v_eps': 'friction_v_eps',
    'model.friction_stick_tau': 'friction_stick_tau', 'model.thorax_anchor': 'thorax_anchor',
    'model.heartbeat.enabled': 'heartbeat_enabled', 'model.heartbeat.shape': 'heartbeat_shape',
    'model.diaphragm.enabled': 'diaphragm_enabled', 'model.diaphragm.shape': 'diaphragm_shape',
    'model.heart_rate_bpm': 'heart_rate_bpm',
}


def validate_options(values: Mapping[str, Any]) -> dict[str, Any]:
    """Every option's value (given or default), each checked; unknown keys refused."""
    unknown = sorted(set(values) - set(OPTIONS_BY_NAME))
    if unknown:
        raise ParameterError(f'{unknown[0]}: unknown option (known: '
                             f'{", ".join(OPTIONS_BY_NAME)})')
    checked = {}
    for option in MODEL_OPTIONS:
        value = values.get(option.name, option.default)
        is_preset_file = (option.name in ('model.preset', 'seat.preset')
                          and isinstance(value, str) and value.endswith(('.yaml', '.yml')))
        checked[option.name] = value if is_preset_file else option.validate(value)
    return checked


def model_from_options(values: Mapping[str, Any]) -> tuple[ModelParams, IntegrationParams]:
    """Parameters from dotted option values; missing keys take their defaults.

    model.preset may also be a path to a preset .yaml file; with input.mounting floor,
    params.seat is seat.preset's (None for rigid: the model as with mounting seat).
    integration.dt is resolved by step.resolve_step (auto, or checked against the friction law).
    """
    checked = validate_options(values)
    choices = {keyword: checked[name] for name, keyword in _BUILD_KEYWORDS.items()}
    params = build_model(read_preset(checked['model.preset']), **choices)
    seat = checked['seat.preset']
    if checked['input.mounting'] == 'floor':
        params = replace(params, seat=load_seat(seat))
    elif seat != RIGID:
        raise ParameterError(f'seat.preset: {seat} needs input.mounting floor (with seat, the '
                             'sensor is on the seat surface: there is no seat to model)')
    integration = resolve_step(params, checked['integration.method'], checked['integration.dt'],
                               checked['integration.allow_unstable'])
    return params, integration


def _flatten(prefix: str, mapping: Mapping[str, Any], out: dict[str, Any]) -> None:
    for key, value in mapping.items():
        name = f'{prefix}.{key}'
        if isinstance(value, Mapping):
            _flatten(name, value, out)
        else:
            out[name] = value


def read_config_options(path: str | Path) -> dict[str, Any]:
    """The dotted model.* / integration.* values of a ROS params file or a plain YAML file.

    ROS params file: ``<node or /**>: ros__parameters: {model: {...}, integration: {...}}``
    (several node entries are merged in file order). Other sections are ignored.
    """
    try:
        document = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ParameterError(f'{path}: cannot read ({error})') from error
    if not isinstance(document, Mapping):
        raise ParameterError(f'{path}: must be a YAML mapping')
    roots = [entry['ros__parameters'] for entry in document.values()
             if isinstance(entry, Mapping) and 'ros__parameters' in entry]
    if not roots:
        roots = [document]
    flat: dict[str, Any] = {}
    for root in roots:
        if not isinstance(root, Mapping):
            raise ParameterError(f'{path}: ros__parameters must be a mapping')
        for key, value in root.items():
            section = str(key).split('.')[0]
            if section not in SECTIONS:
                continue
            if isinstance(value, Mapping):
                _flatten(str(key), value, flat)
            elif not (value is None and key in SECTIONS):  # an empty section is no section
                flat[str(key)] = value
    # input.* is the node's section: only its model options (input.mounting) are read here
    return {k: v for k, v in flat.items() if not k.startswith('input.') or k in OPTIONS_BY_NAME}


def load_config_file(path: str | Path) -> tuple[ModelParams, IntegrationParams]:
    """Parameters from a config file (see read_config_options); unknown model keys refused."""
    try:
        return model_from_options(read_config_options(path))
    except ParameterError as error:
        raise ParameterError(f'{Path(path).name}: {error}') from None
