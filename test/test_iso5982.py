"""The ISO 5982:2001 seat-to-head curve and the linearised model response beside it."""

import numpy as np
import pytest

from seat_occupant_sim.model import load_preset
from seat_occupant_sim.model.iso5982 import band_frequencies, seat_to_head
from seat_occupant_sim.model.linear import frequency_response, linearised_response


@pytest.mark.parametrize('freq, magnitude', [(0.5, 1.00), (4.0, 1.47), (5.0, 1.47),
                                             (20.0, 0.50)])
def test_curve_has_the_standards_values(freq, magnitude):
    assert abs(seat_to_head([freq])[0]) == pytest.approx(magnitude, abs=0.006)


def test_curve_refuses_frequencies_outside_its_band():
    with pytest.raises(ValueError, match='0.5-20 Hz'):
        seat_to_head([0.3])
    with pytest.raises(ValueError):
        seat_to_head([25.0])
    f = band_frequencies()
    assert f[0] == 0.5 and f[-1] == 20.0 and np.all(np.isfinite(seat_to_head(f)))


def test_linearised_response_is_the_exact_one_for_a_linear_preset():
    params = load_preset('muksian_nash_1974_linear')
    freqs = [1.0, 4.5, 12.0]
    assert np.allclose(linearised_response(params, freqs), frequency_response(params, freqs))


def test_stick_limit_moves_back_and_torso_as_one():
    response = linearised_response(load_preset('muksian_nash_1974'), [2.0, 6.0], 'stick')
    assert np.allclose(response[:, 1], response[:, 2])
