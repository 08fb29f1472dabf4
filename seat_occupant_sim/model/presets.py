"""Named parameter sets shipped as YAML (config/presets/<name>.yaml), read and checked strictly.

A preset holds the physical values (masses, element coefficients, friction magnitude, the laws
of the active forces); the modelling choices (friction law, thorax anchor, forces on/off, pulse
shapes, heart rate) are options with defaults, see options.py. Every key of a preset must be
present and known, so a typo cannot fall back silently to a default.
"""

import os
import sys
from pathlib import Path
from typing import Any

import yaml

from seat_occupant_sim.model.params import (
    Body, Element, Friction, ModelParams, ParameterError, PulseForce, check_choice)
from seat_occupant_sim.model.topology import (
    BODY_NAMES, DIAPHRAGM_BODY, ELEMENT_NAMES, HEARTBEAT_BODY, THORAX_ANCHORS, element_joins)

PRESET_DIR_ENV = 'SEAT_OCCUPANT_PRESET_DIR'
TOP_KEYS = ('name', 'description', 'masses_kg', 'elements', 'friction', 'heartbeat', 'diaphragm')
PROVENANCE_KEY = 'fit'
"""Optional: how ``seat-occupant fit`` made the preset (target, band, residual, command); a
record for people, the model never reads it."""
COEFFICIENT_KEYS = ('k1', 'k3', 'c1', 'c3')
PULSE_KEYS = ('peak_base_n', 'peak_per_hz_n', 'duration_heart_periods')
PULSE_PERIOD_BEATS = {'heartbeat': 1.0, 'diaphragm': 2.0}
"""A heartbeat pulse every beat; a diaphragm pulse every 1/f5 = two beats (f5 = f4 / 2)."""


def preset_dirs(kind: str = 'presets') -> list[Path]:
    """Where presets (``kind`` presets; seats: config/seats) are looked for:
    $SEAT_OCCUPANT_PRESET_DIR (model presets only), the source tree, the install."""
    here = Path(__file__).resolve()
    dirs = [here.parents[2] / 'config' / kind]
    # installed: <prefix>/lib/python3.X/site-packages/seat_occupant_sim/model/presets.py
    prefixes = [here.parents[5]] if len(here.parents) > 5 else []
    for prefix in prefixes + [Path(sys.prefix)]:
        dirs.append(prefix / 'share' / 'seat_occupant_sim' / 'config' / kind)
    if kind == 'presets' and os.environ.get(PRESET_DIR_ENV):
        dirs.insert(0, Path(os.environ[PRESET_DIR_ENV]))
    return dirs


def preset_names() -> tuple[str, ...]:
    """Names of the presets found, sorted."""
    names = {p.stem for d in preset_dirs() if d.is_dir() for p in d.glob('*.yaml')}
    return tuple(sorted(names))


def preset_path(name: str) -> Path:
    """The file of a preset name (or name is itself a path to a .yaml file)."""
    return named_file('model.preset', 'preset', name, 'presets', preset_names)


def named_file(key: str, what: str, name: str, kind: str, names) -> Path:
    """The file of ``name`` in preset_dirs(kind), or name itself when it is a .yaml path;
    refused naming ``key`` and the choices (``names()``)."""
    if name.endswith(('.yaml', '.yml')):
        path = Path(name)
        if not path.is_file():
            raise ParameterError(f'{key}: no {what} file {name}')
        return path
    for directory in preset_dirs(kind):
        path = directory / f'{name}.yaml'
        if path.is_file():
            return path
    raise ParameterError(f'{key}: must be one of {", ".join(names())}; got {name!r}')


def read_yaml(path: Path) -> Any:
    """The YAML document of a preset or seat file; a parse error refused with its name."""
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ParameterError(f'{path.name}: not valid YAML ({error})') from error


def require_keys(where: str, mapping: Any, keys: tuple[str, ...],
                 optional: tuple[str, ...] = ()) -> dict:
    if not isinstance(mapping, dict):
        raise ParameterError(f'{where}: must be a mapping with keys {", ".join(keys)}')
    missing = [k for k in keys if k not in mapping]
    unknown = [str(k) for k in mapping if k not in keys + optional]
    if missing or unknown:
        raise ParameterError(f'{where}: ' + '; '.join(
            ([f'missing key(s) {", ".join(missing)}'] if missing else [])
            + ([f'unknown key(s) {", ".join(unknown)}'] if unknown else []))
            + f' (allowed: {", ".join(keys + optional)})')
    return mapping


def read_preset(name: str) -> dict:
    """The preset's raw YAML mapping, its structure checked (values are checked on building)."""
    path = preset_path(name)
    raw = read_yaml(path)
    try:
        require_keys('preset', raw, TOP_KEYS, optional=(PROVENANCE_KEY,))
        if not isinstance(raw.get(PROVENANCE_KEY, {}), dict):
            raise ParameterError(f'{PROVENANCE_KEY}: must be a mapping (the fit\'s record)')
        require_keys('masses_kg', raw['masses_kg'], BODY_NAMES)
        require_keys('elements', raw['elements'], ELEMENT_NAMES)
        for element in ELEMENT_NAMES:
            require_keys(f'elements.{element}', raw['elements'][element], COEFFICIENT_KEYS)
        require_keys('friction', raw['friction'], ('force_n',))
        for pulse in PULSE_PERIOD_BEATS:
            require_keys(pulse, raw[pulse], PULSE_KEYS)
    except ParameterError as error:
        raise ParameterError(f'{path.name}: {error}') from None
    raw['_path'] = str(path)
    return raw


def build_model(raw: dict, **choices: Any) -> ModelParams:
    """ModelParams from a read preset and the modelling choices (keyword names as in
    ModelParams/Friction: friction_model, friction_v_eps, friction_stick_tau, thorax_anchor,
    heartbeat_enabled, heartbeat_shape, diaphragm_enabled, diaphragm_shape, heart_rate_bpm).
    Choices not given take the dataclass defaults."""
    source = Path(raw.get('_path', 'preset')).name
    anchor = check_choice('model.thorax_anchor', choices.get('thorax_anchor', 'torso'),
                          THORAX_ANCHORS)
    try:
        bodies = tuple(Body(n, raw['masses_kg'][n]) for n in BODY_NAMES)
        elements = tuple(Element(n, *element_joins(n, anchor), **raw['elements'][n])
                         for n in ELEMENT_NAMES)
        friction = Friction(raw['friction']['force_n'],
                            **{k: choices[f'friction_{k}'] for k in ('model', 'v_eps',
                                                                     'stick_tau')
                               if f'friction_{k}' in choices})
        pulses = {}
        for pulse, body in (('heartbeat', HEARTBEAT_BODY), ('diaphragm', DIAPHRAGM_BODY)):
            values = raw[pulse]
            pulses[pulse] = PulseForce(
                pulse, body, PULSE_PERIOD_BEATS[pulse], values['duration_heart_periods'],
                values['peak_base_n'], values['peak_per_hz_n'],
                **{k: choices[f'{pulse}_{k}'] for k in ('enabled', 'shape')
                   if f'{pulse}_{k}' in choices})
        return ModelParams(str(raw['name']), bodies, elements, friction, pulses['heartbeat'],
                           pulses['diaphragm'], thorax_anchor=anchor,
                           description=str(raw['description']),
                           **({'heart_rate_bpm': choices['heart_rate_bpm']}
                              if 'heart_rate_bpm' in choices else {}))
    except ParameterError as error:
        if str(error).startswith('model.'):
            raise
        raise ParameterError(f'{source}: {error}') from None


def load_preset(name: str) -> ModelParams:
    """A shipped preset (or a preset .yaml path) with every modelling choice at its default."""
    return build_model(read_preset(name))
