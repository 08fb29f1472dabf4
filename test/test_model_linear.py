"""Linear analysis: the linear preset's exact response against the time domain, and the modes."""

import numpy as np
import pytest
import scipy.linalg

from seat_occupant_sim.model import load_preset, model_from_options, run_sweep
from seat_occupant_sim.model.linear import (
    NotLinearError, frequency_response, linear_matrices, linear_modes)

LINEAR = {'model.preset': 'muksian_nash_1974_linear', 'model.heartbeat.enabled': False,
          'model.diaphragm.enabled': False}
FREQS = [1.0, 3.0, 5.0, 9.0, 17.0, 30.0]


@pytest.mark.parametrize('method', ['rk4', 'rkgill'])
def test_linear_preset_in_time_domain_matches_its_exact_frequency_response(method):
    params, integration = model_from_options({**LINEAR, 'integration.method': method})
    exact = frequency_response(params, FREQS)
    result = run_sweep(params, integration, FREQS)
    assert np.abs(result.peak / np.abs(exact) - 1).max() <= 1e-3
    assert np.abs(result.fundamental / np.abs(exact) - 1).max() <= 1e-3
    assert np.abs(result.phase_deg - np.degrees(np.angle(exact))).max() < 0.1


def test_exact_response_tends_to_rigid_body_at_low_frequency():
    params = load_preset('muksian_nash_1974_linear')
    assert np.allclose(frequency_response(params, [1e-3]), 1.0, atol=1e-5)
    with pytest.raises(NotLinearError, match='not linear'):
        frequency_response(load_preset('muksian_nash_1974'), [5.0])


def test_modes_solve_the_undamped_eigenproblem():
    params = load_preset('muksian_nash_1974_linear')
    m, c, k = linear_matrices(params)
    modes = linear_modes(params)
    assert modes.friction == 'slip' and modes.shapes.shape == (6, 6)
    expected = np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True)) / (2 * np.pi)
    assert np.allclose(modes.frequency_hz, expected)
    for r, f in enumerate(modes.frequency_hz):
        phi = modes.shapes[:, r]
        w = 2 * np.pi * f
        assert np.allclose(k @ phi, w ** 2 * m @ phi, atol=1e-6 * np.abs(k @ phi).max())
        assert modes.damping_ratio[r] == pytest.approx(phi @ c @ phi / (2 * w * phi @ m @ phi))
    assert np.all(modes.eigenvalues.real < 0)


def test_friction_sticks_back_and_torso_together_at_small_motion():
    modes = linear_modes(load_preset('muksian_nash_1974'))
    assert modes.friction == 'stick' and modes.shapes.shape == (6, 5)
    assert np.allclose(modes.shapes[1], modes.shapes[2])     # back and torso move as one
    slip = linear_modes(load_preset('muksian_nash_1974'), friction='slip')
    assert slip.shapes.shape == (6, 6)
