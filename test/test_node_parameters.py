"""Parameters of occupant_node: refused with a reason, the node going on on its old value."""

import math

import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import GetParameters
from std_srvs.srv import Trigger

from helpers.graph import assert_published_at, newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import AccelerationRatios, OccupantState
from seat_occupant_sim.model import model_from_options
from seat_occupant_sim.ros import diagnostics as diag


def get(probe, name):
    response = probe.call(GetParameters, '/occupant_node/get_parameters',
                          GetParameters.Request(names=[name]))
    value = response.values[0]
    return {1: value.bool_value, 2: value.integer_value, 3: value.double_value,
            4: value.string_value}[value.type]


BAD_VALUES = [
    ('excitation.frequency_hz', 'fast', 'type'),
    ('excitation.frequency_hz', 1000.0, 'range'),
    ('excitation.frequency_hz', math.nan, 'nan'),
    ('excitation.amplitude_g', -1.0, 'range'),
    ('publish_rate_hz', 0.0, 'range'),
    ('model.friction_model', 'magic', 'one of'),
    ('integration.dt', 1.0, 'integration.dt'),
    ('integration.dt', 0.01, 'validated at'),
    ('input.topic', 'elsewhere', 'start-up'),
    ('ratios.window_s', math.inf, 'inf'),
]


def test_bad_values_are_refused_with_a_reason_and_the_node_goes_on(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path) as node:
        probe.wait_for(lambda: len(states) > 10, 60, 'states')
        before = {name: get(probe, name) for name, _, _ in BAD_VALUES}
        for name, value, reason in BAD_VALUES:
            result = probe.set_parameters('occupant_node', **{name.replace('.', '__'): value})[0]
            assert not result.successful, (name, value)
            assert reason in result.reason, (name, value, result.reason)
            assert get(probe, name) == before[name]
        count, reports = len(states), len(diagnostics)
        probe.wait_for(lambda: len(diagnostics) > reports and len(states) > count + 100, 20,
                       'states and diagnostics after the refusals')
        assert node.alive()
        status = newest_values(diagnostics, 'parameters')
        assert status['_message'] and 'ratios.window_s' in status['_message']
    assert all(math.isfinite(v) for m in states for v in m.acceleration)


def test_runtime_change_applies_now_and_structural_change_at_reset(tmp_path, probe):
    probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path):
        result = probe.set_parameters('occupant_node', excitation__frequency_hz=8.0,
                                      model__friction_model='karnopp')
        assert all(r.successful for r in result), [r.reason for r in result]
        assert get(probe, 'excitation.frequency_hz') == 8.0
        response = probe.call(Trigger, '/occupant_node/reset', Trigger.Request())
    assert response.success and 'model.friction_model' in response.message


def test_invalid_params_file_values_fall_back_to_defaults(tmp_path, probe):
    params = yaml.safe_load(open('config/occupant.yaml'))
    section = params['occupant_node']['ros__parameters']
    section['publish_rate_hz'] = -5.0
    section['excitation']['frequency_hz'] = float('nan')
    section['model']['friction_model'] = 'magic'
    bad_file = tmp_path / 'bad.yaml'
    bad_file.write_text(yaml.safe_dump(params))
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path, params_file=bad_file) as node:
        probe.wait_for(lambda: len(states) > 50, 60, 'states despite a bad params file')
        assert get(probe, 'publish_rate_hz') == 200.0
        assert get(probe, 'model.friction_model') != 'magic'
        output = node.output()
    for name in ('publish_rate_hz', 'excitation.frequency_hz', 'model.friction_model'):
        assert f'parameter refused: {name}' in output, output


def test_integer_in_a_params_file_is_taken_for_a_float_parameter(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path, excitation__frequency_hz=4):
        probe.wait_for(lambda: len(states) > 10, 60, 'states')
        assert get(probe, 'excitation.frequency_hz') == 4.0


def test_rates_change_at_run_time(tmp_path, probe):
    """The new rates in the node's own stamps (helpers.graph.assert_published_at), not
    arrivals here."""
    states = probe.listen(OccupantState, 'occupant/state')
    ratios = probe.listen(AccelerationRatios, 'occupant/acceleration_ratios')
    with NodeProcess(tmp_path):
        probe.wait_for(lambda: len(states) > 100, 60, 'states')
        assert_published_at(states[-100:], 1 / 200.0)
        result = probe.set_parameters('occupant_node', publish_rate_hz=50.0,
                                      ratios__rate_hz=2.0)
        assert all(r.successful for r in result), [r.reason for r in result]
        # from the next tick; what was already queued before it may still come in
        first_state, first_ratio = len(states) + 20, len(ratios) + 2
        probe.wait_for(lambda: len(states) > first_state + 100 and len(ratios) > first_ratio + 20,
                       180, '100 states and 20 ratios at the new rates')
    assert_published_at(states[first_state:], 1 / 50.0)
    assert_published_at(ratios[first_ratio:], 1 / 2.0)


def test_an_unstable_step_is_refused_with_the_reason_unless_asked_for_and_then_reported(
        tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, model__friction_model='tanh'):
        probe.wait_for(lambda: len(states) > 10 and diagnostics, 60, 'states, diagnostics')
        dt = float(newest_values(diagnostics, 'stepping')['substep_dt_s'])
        offline = model_from_options({'model.friction_model': 'tanh'})[1].dt
        assert abs(dt - offline) < 1e-9 * offline    # auto: the offline tools' step, as printed
        for change, words in (({'integration__dt': 1e-4}, 'tanh is stiff'),
                              ({'model__friction_model': 'signum'}, 'signum with accelerations taken at step ends')):
            result = probe.set_parameters('occupant_node', **change)[0]
            assert not result.successful and words in result.reason
            assert 'allow_unstable' in result.reason
        assert get(probe, 'integration.dt') == 0.0
        for change in ({'integration__allow_unstable': True}, {'integration__dt': 1e-4}):
            result = probe.set_parameters('occupant_node', **change)[0]
            assert result.successful, result.reason
        assert probe.call(Trigger, '/occupant_node/reset', Trigger.Request()).success
        reports = len(diagnostics)
        probe.wait_for(lambda: len(diagnostics) > reports + 1, 20, 'diagnostics after reset')
    model = newest_values(diagnostics, 'model')
    assert model['_level'] == diag.WARN and 'unstable step' in model['_message']
    assert 'tanh is stiff' in model['unstable_step']
    assert float(newest_values(diagnostics, 'stepping')['substep_dt_s']) == 1e-4
