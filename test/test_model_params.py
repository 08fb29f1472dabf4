"""Parameters: presets load as shipped, options and config files are checked key by key."""

import math
from pathlib import Path

import pytest
import yaml

from seat_occupant_sim.model import (
    BODY_NAMES, MODEL_OPTIONS, IntegrationParams, ParameterError, load_config_file, load_preset,
    model_from_options)
from seat_occupant_sim.model.presets import preset_names, preset_path

LB, SLUG = 4.4482216152605, 14.593903


def test_shipped_presets_and_their_si_values():
    assert {'muksian_nash_1974', 'muksian_nash_1974_high_c',
            'muksian_nash_1974_linear'} <= set(preset_names())
    low = load_preset('muksian_nash_1974')
    assert [b.name for b in low.bodies] == list(BODY_NAMES)
    assert low.masses[0] == pytest.approx(0.372 * SLUG, rel=1e-6)
    assert low.friction.force == pytest.approx(72 * LB, rel=1e-6)
    spine = low.elements[0]
    assert (spine.k1, spine.c1) == pytest.approx((3600 * SLUG, 245 * SLUG), rel=1e-6)
    high = load_preset('muksian_nash_1974_high_c')
    assert high.elements[2].c3 == pytest.approx(370 * 157.08746, rel=1e-6)
    linear = load_preset('muksian_nash_1974_linear')
    assert linear.is_linear and not low.is_linear and linear.heartbeat.enabled


def test_options_table_covers_every_key_with_defaults_and_ranges():
    names = [o.name for o in MODEL_OPTIONS]
    assert len(names) == len(set(names))
    for required in ('model.preset', 'model.friction_model', 'model.thorax_anchor',
                     'model.heartbeat.enabled', 'integration.method', 'integration.dt'):
        assert required in names
    for option in MODEL_OPTIONS:
        assert option.description
        assert option.validate(option.default) == option.default
        if option.type is float:
            assert option.minimum <= option.default <= option.maximum
    params, integration = model_from_options({})
    assert integration == IntegrationParams('rk4', 1e-4)
    assert params.friction.model == 'karnopp' and params.thorax_anchor == 'torso'


def test_options_override_the_preset_choices():
    params, integration = model_from_options({
        'model.preset': 'muksian_nash_1974_high_c', 'model.friction_model': 'tanh',
        'model.thorax_anchor': 'back', 'model.heartbeat.enabled': False,
        'model.diaphragm.shape': 'rectangle', 'model.heart_rate_bpm': 60,
        'integration.method': 'rkgill', 'integration.dt': 1e-5})
    assert params.name == 'muksian_nash_1974_high_c'
    assert params.friction.model == 'tanh' and params.thorax_anchor == 'back'
    assert params.elements[3].b == BODY_NAMES.index('back')
    assert not params.heartbeat.enabled and params.diaphragm.shape == 'rectangle'
    assert params.heart_rate_bpm == 60.0
    assert integration == IntegrationParams('rkgill', 1e-5)


@pytest.mark.parametrize('key, value, words', [
    ('model.friction_model', 'magic', ['model.friction_model', 'one of tanh, karnopp, signum']),
    ('model.friction_v_eps', 'fast', ['model.friction_v_eps', 'type']),
    ('model.friction_v_eps', math.nan, ['model.friction_v_eps', 'finite', '[1e-07, 0.1]']),
    ('model.friction_v_eps', -1.0, ['within [1e-07, 0.1] m/s']),
    ('integration.dt', 1.0, ['integration.dt', 'within [0, 0.01] s']),
    ('integration.dt', 5e-7, ['integration.dt', '0 (auto) or within [1e-06, 0.01] s']),
    ('integration.dt', math.inf, ['integration.dt', 'finite']),
    ('integration.method', 'euler', ['integration.method', 'rk4, rkgill']),
    ('model.heartbeat.enabled', 1, ['model.heartbeat.enabled', 'bool']),
    ('model.heartbeat.shape', 'square', ['model.heartbeat.shape', 'half_sine']),
    ('model.thorax_anchor', 'head', ['model.thorax_anchor', 'torso, back']),
    ('model.heart_rate_bpm', 400.0, ['model.heart_rate_bpm', 'within [30, 220]']),
    ('model.preset', 'nobody', ['model.preset', 'muksian_nash_1974']),
    ('model.damping', 'high', ['model.damping', 'unknown option']),
])
def test_bad_option_values_are_refused_naming_key_and_range(key, value, words):
    with pytest.raises(ParameterError) as error:
        model_from_options({key: value})
    for word in words:
        assert word in str(error.value)


def _preset_copy(tmp_path: Path, edit) -> str:
    raw = yaml.safe_load(preset_path('muksian_nash_1974').read_text())
    edit(raw)
    path = tmp_path / 'edited.yaml'
    path.write_text(yaml.safe_dump(raw))
    return str(path)


@pytest.mark.parametrize('edit, words', [
    (lambda r: r['masses_kg'].__setitem__('head', -5.0), ['masses_kg.head', 'within', 'kg']),
    (lambda r: r['masses_kg'].__setitem__('torso', 'heavy'), ['masses_kg.torso', 'type']),
    (lambda r: r['elements']['costovertebral'].__setitem__('k1', -1.0),
     ['elements.costovertebral.k1', 'within [0,', 'N/m']),
    (lambda r: r['elements']['cervical_spine'].__setitem__('c1', math.nan),
     ['elements.cervical_spine.c1', 'finite']),
    (lambda r: r['elements']['cervical_spine'].pop('c3'), ['elements.cervical_spine',
                                                           'missing key(s) c3']),
    (lambda r: r['friction'].__setitem__('mu', 0.3), ['friction', 'unknown key(s) mu']),
    (lambda r: r.pop('heartbeat'), ['preset', 'missing key(s) heartbeat']),
    (lambda r: r['diaphragm'].__setitem__('duration_heart_periods', 3.0),
     ['diaphragm.duration_heart_periods', 'within']),
    (lambda r: r['elements'].__setitem__('neck', {}), ['elements', 'unknown key(s) neck']),
])
def test_bad_preset_files_are_refused_naming_key(tmp_path, edit, words):
    path = _preset_copy(tmp_path, edit)
    with pytest.raises(ParameterError) as error:
        model_from_options({'model.preset': path})
    assert str(error.value).startswith('edited.yaml: ')
    for word in words:
        assert word in str(error.value)


def test_ros_params_file_model_section_is_read_and_other_sections_ignored(tmp_path):
    path = tmp_path / 'node.yaml'
    path.write_text(yaml.safe_dump({'occupant_node': {'ros__parameters': {
        'publish_rate_hz': 200.0, 'excitation': {'frequency_hz': 5.0},
        'model': {'preset': 'muksian_nash_1974_high_c', 'friction_model': 'tanh',
                  'heartbeat': {'enabled': False}},
        'integration': {'dt': 1.2e-5}}}}))
    params, integration = load_config_file(path)
    assert params.name == 'muksian_nash_1974_high_c' and params.friction.model == 'tanh'
    assert not params.heartbeat.enabled and params.diaphragm.enabled
    assert integration.dt == 1.2e-5


def test_plain_yaml_config_and_unknown_model_keys(tmp_path):
    plain = tmp_path / 'plain.yaml'
    plain.write_text('model:\n  thorax_anchor: back\nintegration:\n  method: rkgill\n')
    params, integration = load_config_file(plain)
    assert params.thorax_anchor == 'back' and integration.method == 'rkgill'
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    model:\n      frition_model: tanh\n')
    with pytest.raises(ParameterError, match='bad.yaml: model.frition_model: unknown option'):
        load_config_file(bad)


def test_dataclasses_refuse_bad_values_when_built_in_code():
    with pytest.raises(ParameterError, match='integration.dt'):
        IntegrationParams('rk4', 1e-7)
    with pytest.raises(ParameterError, match='integration.method'):
        IntegrationParams('euler', 1e-4)
