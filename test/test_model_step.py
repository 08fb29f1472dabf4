"""integration.dt: auto by friction law, an explicit step beyond the law's limit refused."""

import argparse
import warnings
from contextlib import nullcontext

import numpy as np
import pytest
import yaml

from seat_occupant_sim.cli.inputs import load_model
from seat_occupant_sim.model import (IntegrationParams, MODEL_OPTIONS, ParameterError,
                                     model_from_options)
from seat_occupant_sim.model.friction import (FrictionWarning, friction_warnings,
                                              KARNOPP_VALIDATED, stable_step_limit)
from seat_occupant_sim.model.topology import BACK
from seat_occupant_sim.model.params import FRICTION_MODELS
from seat_occupant_sim.contract import AUTO_STEP_MARGIN, AUTO_STEP_S
from seat_occupant_sim.ros.model_rule import model_for
from seat_occupant_sim.ros.node_options import NODE_OPTIONS


def law(name, **options):
    return model_from_options({'model.friction_model': name, **options})


def whole_steps(period_s: float, dt: float) -> bool:
    return abs(period_s / dt - round(period_s / dt)) < 1e-9


def test_auto_keeps_the_default_step_where_the_law_allows_it():
    params, integration = law('karnopp')
    assert integration == IntegrationParams('rk4', AUTO_STEP_S)
    assert not friction_warnings(params, integration)


def assert_largest_whole_fraction_under_the_limit(params, integration):
    limit = stable_step_limit(params)
    assert limit < AUTO_STEP_S and integration.dt <= AUTO_STEP_MARGIN * limit
    assert not friction_warnings(params, integration)
    n = round(AUTO_STEP_S / integration.dt)
    assert whole_steps(AUTO_STEP_S, integration.dt)
    assert AUTO_STEP_S / (n - 1) > AUTO_STEP_MARGIN * limit      # the largest such
    for rate_hz in (1000, 500, 200, 100, 50):      # a node's tick of whole 0.1 ms: whole steps
        assert whole_steps(1 / rate_hz, integration.dt)


@pytest.mark.parametrize('name', ['tanh', 'signum'])
def test_auto_takes_the_largest_whole_fraction_of_the_default_under_the_limit(name):
    assert_largest_whole_fraction_under_the_limit(*law(name))


def test_karnopp_with_a_narrow_stick_band_needs_a_shorter_step():
    params, integration = law('karnopp', **{'model.friction_v_eps': 3.048e-5})
    assert stable_step_limit(params) == pytest.approx(1e-5)    # a tenth of the band: a tenth
    assert_largest_whole_fraction_under_the_limit(params, integration)


NODE_DEFAULTS = {**{o.name: o.default for o in MODEL_OPTIONS},
                 **{o.option.name: o.option.default for o in NODE_OPTIONS}}


@pytest.mark.parametrize('name', FRICTION_MODELS)
@pytest.mark.parametrize('rate_hz', [30.0, 200.0, 300.0, 1000.0, 2000.0])
@pytest.mark.parametrize('v_eps', [None, 3.048e-5])
@pytest.mark.parametrize('seat', [None, 'suspension_seat'])
def test_the_node_and_the_offline_tools_resolve_the_same_step(name, rate_hz, v_eps, seat,
                                                             tmp_path):
    """One params file, read by the node's rule (at its publish rate) and by the offline
    tools' --config: the same model and step, for every friction law and stick band, on the
    seat or on a seat under the pelvis."""
    model = {'friction_model': name, **({} if v_eps is None else {'friction_v_eps': v_eps})}
    mounting = {} if seat is None else {'input.mounting': 'floor', 'seat.preset': seat}
    unstable = name == 'signum'     # the node runs signum only when asked to
    config = tmp_path / 'occupant.yaml'
    config.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'publish_rate_hz': rate_hz, 'model': model,
        'integration': {'allow_unstable': unstable},
        **({} if seat is None else {'input': {'mounting': 'floor'}, 'seat': {'preset': seat}})}}}))
    offline = load_model(argparse.Namespace(config=config, preset=None, mounting=None,
                                            seat=None))
    node = model_for({**NODE_DEFAULTS, 'publish_rate_hz': rate_hz,
                      'integration.allow_unstable': unstable, **mounting,
                      **{f'model.{key}': value for key, value in model.items()}})
    assert node == offline and (node[0].seat is None) == (seat is None)


@pytest.mark.parametrize('name, dt, words', [
    ('tanh', 1e-4, ['tanh is stiff', '1.49e-05 s', 'auto: 1.25e-05 s', '--allow-unstable']),
    ('signum', 1e-3, ['signum chatters', '1.06e-05 s', 'allow_unstable']),
    ('karnopp', 5e-4, ['karnopp at dt = 0.0005 s', 'validated']),
])
def test_an_explicit_step_beyond_the_limit_is_refused_with_the_reason(name, dt, words):
    with pytest.raises(ParameterError) as error:
        law(name, **{'integration.dt': dt})
    for word in words:
        assert word in str(error.value)
    params, integration = law(name, **{'integration.dt': dt, 'integration.allow_unstable': True})
    assert integration.dt == dt and friction_warnings(params, integration)


def test_explicit_steps_within_the_limit_are_taken_as_given():
    assert law('tanh', **{'integration.dt': 1e-5})[1].dt == 1e-5
    assert law('karnopp', **{'integration.dt': 3e-5, 'integration.method': 'rkgill'})[1] \
        == IntegrationParams('rkgill', 3e-5)


# The limits shown in the integration itself, not restated: each law run at and beyond its
# step on the same drive. Measured (5 Hz, 1 g, from rest, 0.6 s, forces on):
# tanh's largest step-to-step change of the back's acceleration is 0.001 g at 0.5x its limit,
# 0.0018 g at 0.9x and 0.19 g at 1.1x (the unstable stiff mode grows until the tanh saturates,
# then chatters); karnopp's peak ARs (forces on, 1-30 Hz) are within 3.7e-5 of dt = 1e-5 s at
# its validated 1e-4 s and off by up to 0.82 % at 2e-4 s (diaphragm, 3 Hz).
G = 9.80665


def back_acceleration_jumps_g(name: str, dt: float, f_hz: float = 5.0, seconds: float = 0.6):
    from seat_occupant_sim.model import Simulator
    params, integration = law(name, **{'integration.dt': dt, 'integration.allow_unstable': True})
    with pytest.warns(FrictionWarning) if dt > stable_step_limit(params) else nullcontext():
        sim = Simulator(params, integration)
    sim.set_seat_frequency(f_hz)
    n = round(seconds / sim.dt)
    acc = sim.advance(-G * np.sin(2 * np.pi * f_hz * sim.dt / 2 * np.arange(2 * n + 1)))
    assert sim.is_finite()
    return np.abs(np.diff(acc[:, BACK])).max() / G


def test_tanh_is_smooth_at_0_9_of_its_limit_and_chatters_at_1_1():
    """0.01 g: five times the measured 0.0018 g at 0.9x, a twentieth of the 0.19 g at 1.1x."""
    limit = stable_step_limit(law('tanh')[0])
    assert back_acceleration_jumps_g('tanh', 0.9 * limit) < 0.01
    assert back_acceleration_jumps_g('tanh', 1.1 * limit) > 0.05


def test_signum_chatters_at_any_step_and_its_limit_is_one_of_accuracy():
    """signum's limit is not a stability edge: it flips by 2F/m_back (9.6 g) at 0.5x, 0.9x
    and 1.1x of it alike. What the limit buys is accuracy of the sweep's velocity-based ARs
    (forces off, 5 and 10 Hz, against karnopp, the law signum converges to): measured 0.10 %
    at 0.9x, 0.09 % at 1.1x (no edge there), 2.5 % at 3x and 7.2 % at 9.4x (1e-4 s). Held:
    within 0.3 % at 0.9x (three times the measured), over 1 % at 3x (0.4 of the measured)."""
    from seat_occupant_sim.model import run_sweep
    params = law('signum')[0]
    limit = stable_step_limit(params)
    for factor in (0.5, 0.9, 1.1):
        assert back_acceleration_jumps_g('signum', factor * limit) > 5.0
    forces_off = {'model.heartbeat.enabled': False, 'model.diaphragm.enabled': False,
                  'integration.allow_unstable': True}
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', FrictionWarning)
        karnopp = run_sweep(*law('karnopp', **forces_off), [5.0, 10.0]).ratios
        off = {factor: np.abs(run_sweep(*law('signum', **forces_off,
                                             **{'integration.dt': factor * limit}),
                                        [5.0, 10.0]).ratios / karnopp - 1).max()
               for factor in (0.9, 3.0)}
    assert off[0.9] < 3e-3 and off[3.0] > 1e-2, off


def test_karnopp_holds_at_its_validated_step_and_not_at_twice_it():
    """Peak ARs at 3 Hz, forces on, against dt = 1e-5 s: within 2e-4 (five times the measured
    3.7e-5) at the validated step; more than 0.4 % off (half the measured 0.82 %) at twice it."""
    from seat_occupant_sim.model import run_sweep
    dt_validated = KARNOPP_VALIDATED[0]
    ratios = {}
    for dt in (1e-5, dt_validated, 2 * dt_validated):
        params, integration = law('karnopp', **{'integration.dt': dt,
                                                'integration.allow_unstable': True})
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', FrictionWarning)
            ratios[dt] = run_sweep(params, integration, [3.0], ratio='peak').ratios[0]
    assert np.abs(ratios[dt_validated] / ratios[1e-5] - 1).max() < 2e-4
    assert np.abs(ratios[2 * dt_validated] / ratios[1e-5] - 1).max() > 4e-3
