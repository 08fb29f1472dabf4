"""integration.dt: auto by friction law, an explicit step beyond the law's limit refused."""

import pytest

from seat_occupant_sim.model import IntegrationParams, ParameterError, model_from_options
from seat_occupant_sim.model.friction import friction_warnings, stable_step_limit
from seat_occupant_sim.model.step import AUTO_MARGIN, DEFAULT_DT


def law(name, tick_s=None, **options):
    return model_from_options({'model.friction_model': name, **options}, tick_s)


def test_auto_keeps_the_default_step_where_the_law_allows_it():
    params, integration = law('karnopp')
    assert integration == IntegrationParams('rk4', DEFAULT_DT)
    assert not friction_warnings(params, integration)
    _, in_node = law('karnopp', tick_s=1 / 200)
    assert in_node.dt == DEFAULT_DT     # the node's default behaviour is unchanged


@pytest.mark.parametrize('name', ['tanh', 'signum'])
def test_auto_takes_the_largest_step_under_the_limit_with_margin(name):
    params, integration = law(name)
    limit = stable_step_limit(params)
    assert limit < DEFAULT_DT and integration.dt == pytest.approx(AUTO_MARGIN * limit)
    assert not friction_warnings(params, integration)
    for tick in (1 / 200, 1 / 1000, 1 / 30):      # the node: a tick is whole steps
        _, in_node = law(name, tick_s=tick)
        steps = tick / in_node.dt
        assert abs(steps - round(steps)) < 1e-9 and in_node.dt <= AUTO_MARGIN * limit
        assert (tick / (round(steps) - 1)) > AUTO_MARGIN * limit   # and the largest such


def test_karnopp_with_a_narrow_stick_band_needs_a_shorter_step():
    params, integration = law('karnopp', **{'model.friction_v_eps': 3.048e-5})
    assert integration.dt == pytest.approx(AUTO_MARGIN * 1e-5)


@pytest.mark.parametrize('name, dt, words', [
    ('tanh', 1e-4, ['tanh is stiff', '1.49e-05 s', 'auto: 1.342e-05 s', '--allow-unstable']),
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
