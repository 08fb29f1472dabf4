"""The paper's experiment: reference rows, steady state, friction laws compared on the sweep."""

import math
import warnings

import numpy as np
import pytest

from seat_occupant_sim.model import IntegrationParams, Simulator, model_from_options, run_sweep
from seat_occupant_sim.model.aot import sweep_kernels
from seat_occupant_sim.model.experiment import (SteadyStateWarning, measure_frequency,
                                                steady_response)
from seat_occupant_sim.model.forcing import heart_rate_hz
from seat_occupant_sim.model.friction import FrictionWarning
from seat_occupant_sim.model.ratios import fundamental_ratio, peak_ratio, rms_ratio

# The model spec's "Results to expect" (docs/model.md): low damping, tanh friction (v_eps 3.048e-4
# m/s), forces off
REFERENCE = {
    1.0: [1.031, 1.028, 1.035, 1.042, 1.038, 1.030],
    5.0: [1.108, 1.088, 1.065, 1.035, 0.993, 0.953],
    12.0: [0.803, 0.791, 0.791, 0.705, 0.647, 0.593],
}
FORCES_OFF = {'model.heartbeat.enabled': False, 'model.diaphragm.enabled': False}
# Measured against the rows (rk4 and rkgill alike): tanh at dt = 1e-5 s within 5.06e-4 (the
# rows' own rounding, 5e-4, plus 6e-6); karnopp at 1e-4 s within 1.57e-3 (0.18 %: the two
# regularisations of the sign function differ). Held at twice the measured.
TANH_ROWS_ATOL, KARNOPP_ROWS_ATOL = 1e-3, 3e-3
PAPER_FREQS = np.arange(1.0, 31.0)


def setup(**options):
    return model_from_options({**FORCES_OFF, **options})


@pytest.mark.parametrize('method', ['rk4', 'rkgill'])
def test_reference_rows_with_tanh_friction_at_its_stable_step(method):
    params, integration = setup(**{'model.friction_model': 'tanh', 'integration.dt': 1e-5,
                                   'integration.method': method})
    result = run_sweep(params, integration, list(REFERENCE))
    assert result.converged.all()
    assert np.allclose(result.peak, list(REFERENCE.values()), rtol=0, atol=TANH_ROWS_ATOL)


@pytest.mark.parametrize('method', ['rk4', 'rkgill'])
def test_reference_rows_with_the_default_friction_at_dt_1e_4(method):
    params, integration = setup(**{'integration.method': method})
    assert params.friction.model == 'karnopp' and integration.dt == 1e-4
    result = run_sweep(params, integration, list(REFERENCE))
    assert np.allclose(result.peak, list(REFERENCE.values()), rtol=0, atol=KARNOPP_ROWS_ATOL)


def test_tanh_at_dt_1e_4_chatters_and_says_so():
    params, _ = setup(**{'model.friction_model': 'tanh'})
    with pytest.warns(FrictionWarning, match='stiff'), pytest.warns(SteadyStateWarning):
        result = run_sweep(params, IntegrationParams(dt=1e-4), [5.0], max_settle_s=2.0)
    assert not result.converged[0]


SIGNUM_CHECK_HZ = [5.0, 10.0, 15.0]


@pytest.fixture(scope='module')
def karnopp_5_10_15():
    return run_sweep(*setup(), SIGNUM_CHECK_HZ)


@pytest.mark.parametrize('method', ['rk4', 'rkgill'])
def test_signum_ratios_agree_with_karnopp_at_the_auto_step(method, karnopp_5_10_15):
    params, integration = setup(**{'model.friction_model': 'signum',
                                   'integration.method': method})
    assert integration.dt < 1.1e-5                   # auto: under signum's limit
    with warnings.catch_warnings():
        warnings.simplefilter('error')               # nothing to warn about
        signum = run_sweep(params, integration, SIGNUM_CHECK_HZ, workers=2)
    karnopp = karnopp_5_10_15
    assert np.abs(signum.peak / karnopp.peak - 1).max() < 0.02
    assert np.abs(signum.fundamental / karnopp.fundamental - 1).max() < 0.005
    assert np.abs(signum.phase_deg - karnopp.phase_deg).max() < 0.5
    # what the step ends sample is not: the back's acceleration jumps at every flip
    response = steady_response(params, integration, 10.0)
    assert peak_ratio(response.body_acc, response.seat_acc)[1] > 3.0


def test_signum_ratios_converge_with_dt(karnopp_5_10_15):
    params, _ = setup(**{'model.friction_model': 'signum', 'integration.method': 'rkgill'})
    karnopp = karnopp_5_10_15.peak[1, 1]             # back at 10 Hz
    errors = []
    for dt in (1e-4, 3e-5, 1e-5):
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', FrictionWarning)  # 1e-4 and 3e-5 are beyond
            result = run_sweep(params, IntegrationParams('rkgill', dt), [10.0])
        errors.append(abs(result.peak[0, 1] / karnopp - 1))
    assert errors[0] > 0.01 and errors[0] > errors[1] > errors[2] and errors[2] < 0.002


def test_default_friction_agrees_with_tanh_within_1_percent_on_the_sweep():
    karnopp = run_sweep(*setup(), PAPER_FREQS)
    tanh = run_sweep(*setup(**{'model.friction_model': 'tanh', 'integration.dt': 1e-5}),
                     PAPER_FREQS, workers=2)
    assert karnopp.converged.all() and tanh.converged.all()
    assert np.abs(karnopp.peak / tanh.peak - 1).max() < 0.01
    assert np.abs(karnopp.fundamental / tanh.fundamental - 1).max() < 0.01


def test_sweep_is_the_simulator_driven_from_rest_by_the_same_sinusoid():
    params, integration = model_from_options({})          # forces on, paper's defaults
    response = steady_response(params, integration, 5.0)
    n = round(1 / (5.0 * response.dt))
    beats_per_cycle = heart_rate_hz(5.0) / 5.0      # the window covers two heartbeats
    assert response.window_cycles == math.ceil(2 / beats_per_cycle) == 7
    assert response.dt == 1e-4 and response.converged
    sim = Simulator(params, IntegrationParams(integration.method, response.dt))
    sim.set_seat_frequency(5.0)
    cycle = -9.80665 * np.sin(2 * np.pi * 5.0 * response.dt * 0.5 * np.arange(2 * n + 1))
    for _ in range(response.settle_cycles):
        sim.advance(cycle)
    window = np.concatenate([sim.advance(cycle).copy() for _ in range(response.window_cycles)])
    assert np.allclose(window, response.body_acc, rtol=0, atol=1e-9)


def test_ratios_from_velocities_match_the_step_end_samples_of_a_smooth_law():
    params, integration = model_from_options({})  # forces on: the window is not periodic
    kernels = sweep_kernels()
    for f in (5.0, 13.0, 20.0):
        response = steady_response(params, integration, f)
        peak, fundamental, _, rms = measure_frequency(f, params, integration, 1.0, 1e-7, 60.0,
                                                      kernels)[:4]
        step_end_fundamental, _ = fundamental_ratio(response.body_acc, response.seat_acc,
                                                    response.window_cycles)
        assert np.allclose(peak, peak_ratio(response.body_acc, response.seat_acc), rtol=2e-3)
        assert np.allclose(rms, rms_ratio(response.body_acc, response.seat_acc), rtol=1e-3)
        assert np.allclose(fundamental, step_end_fundamental, rtol=1e-3)


def test_steady_state_means_the_head_repeats_cycle_after_cycle():
    params, integration = setup()
    for f in (1.0, 12.0, 20.0):
        response = steady_response(params, integration, f)
        later = steady_response(params, integration, f, tol=1e-10)
        assert response.converged and later.settle_cycles > response.settle_cycles
        assert np.allclose(peak_ratio(response.body_acc, response.seat_acc),
                           peak_ratio(later.body_acc, later.seat_acc), rtol=1e-4, atol=0)


def test_heart_and_diaphragm_move_the_viscera_but_barely_the_head():
    on = run_sweep(*model_from_options({}), [5.0, 20.0])
    off = run_sweep(*setup(), [5.0, 20.0])
    assert on.converged.all()
    change = np.abs(on.peak / off.peak - 1)
    assert change[:, 0].max() < 0.01           # head
    assert change[:, 4].max() > 0.005          # diaphragm: its own muscle force


def test_ratio_definitions_and_result_shape():
    result = run_sweep(*setup(), [3.0, 7.0], ratio='fundamental')
    assert result.ratios.shape == (2, 6) and result.ratios is result.fundamental
    assert result.definition.startswith('fundamental: ')
    assert np.all(result.phase_deg < 0)        # bodies lag the seat at 3 and 7 Hz
    assert np.all(np.abs(result.fundamental - result.peak) < 0.05)
    with pytest.raises(ValueError, match='ratio'):
        run_sweep(*setup(), [3.0], ratio='mean')


def test_ratio_functions_on_a_known_signal():
    t = np.arange(400) / 400.0                  # exactly 2 cycles of 2 Hz at 400 samples/s
    seat = np.sin(2 * np.pi * 2 * t)
    body = np.stack([0.5 * np.sin(2 * np.pi * 2 * t - np.pi / 3)] * 6, axis=1)
    amplitude, phase = fundamental_ratio(body, seat, cycles=2)
    assert np.allclose(amplitude, 0.5) and np.allclose(phase, -60.0)
    assert np.allclose(peak_ratio(body, seat), 0.5, rtol=1e-3)
    assert np.allclose(rms_ratio(body, seat), 0.5)


def test_bad_sweep_inputs_are_refused():
    params, integration = setup()
    with pytest.raises(ValueError, match='frequency'):
        run_sweep(params, integration, [0.0])
    with pytest.raises(ValueError, match='steps per cycle'), pytest.warns(FrictionWarning):
        run_sweep(params, IntegrationParams(dt=1e-2), [10.0])
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        run_sweep(params, integration, [30.0])   # the default set-up warns about nothing
