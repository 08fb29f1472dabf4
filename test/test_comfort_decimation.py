"""The decimation filter without scipy.signal: closed-form Chebyshev I design and the compiled
sosfilt give scipy's cheby1 sections and sosfilt's samples, the weighting response sosfreqz's
(scipy is the reference here)."""

import numpy as np
import pytest
from scipy import signal

from seat_occupant_sim.comfort.chebyshev import cheby1_lowpass_sos
from seat_occupant_sim.comfort.digital import design_sos, digital_response
from seat_occupant_sim.comfort.substep_comfort import ANTI_ALIAS, Decimator


@pytest.mark.parametrize('order, ripple_db, wn', [(8, 0.05, 0.08), (8, 0.05, 0.8 / 3),
                                                  (8, 0.05, 0.8), (4, 1.0, 0.3),
                                                  (2, 0.5, 0.5), (6, 3.0, 0.01)])
def test_sections_are_scipys_cheby1(order, ripple_db, wn):
    ours = cheby1_lowpass_sos(order, ripple_db, wn)
    theirs = signal.cheby1(order, ripple_db, wn, output='sos')
    assert ours.shape == theirs.shape
    assert np.abs(ours - theirs).max() < 1e-10


@pytest.mark.parametrize('order, ripple_db, wn', [(7, 0.05, 0.1), (0, 0.05, 0.1),
                                                  (8, 0.05, 1.0), (8, 0.05, 0.0),
                                                  (8, 0.0, 0.1)])
def test_designs_it_cannot_give_are_refused(order, ripple_db, wn):
    with pytest.raises(ValueError):
        cheby1_lowpass_sos(order, ripple_db, wn)


def test_decimation_in_blocks_is_sosfilt_of_the_whole_record_every_factor_th_row():
    factor, rng = 10, np.random.default_rng(3)
    x = rng.normal(size=(5003, 5))
    order, ripple_db, corner = ANTI_ALIAS
    sos = signal.cheby1(order, ripple_db, corner / factor, output='sos')
    sos[0, :3] /= signal.sosfreqz(sos, worN=[0.0])[1].real[0]       # unity gain at DC
    reference = signal.sosfilt(sos, x, axis=0)[factor - 1::factor]
    decimator = Decimator(factor, 5)
    cuts = [0, 1, 7, 10, 333, 2000, 2001, 5003]
    out = np.concatenate([decimator.process(x[a:b]) for a, b in zip(cuts, cuts[1:])])
    assert out.shape == reference.shape
    assert np.abs(out - reference).max() < 1e-12 * np.abs(reference).max()


@pytest.mark.parametrize('name, fs', [('Wk', 1000.0), ('Wd', 400.0), ('Wf', 20.0)])
def test_digital_response_is_sosfreqz(name, fs):
    f = np.geomspace(0.05, 0.49 * fs, 300)
    _, reference = signal.sosfreqz(design_sos(name, fs), worN=f, fs=fs)
    assert np.abs(digital_response(name, fs, f) / reference - 1.0).max() < 1e-8


def test_the_anti_alias_filter_passes_the_comfort_band_at_unity_gain():
    """scipy's decimate filter (even-order Chebyshev I) sits 0.57 % low from DC to ~20 Hz,
    where Wk and Wd weigh most; ours is set to 1 at DC: within 0.1 % to 20 Hz and its ripple
    (+0.58 % at 80 Hz, the band's top) on the other side."""
    f = np.geomspace(0.1, 80.0, 200)
    _, gain = signal.sosfreqz(Decimator(10, 1).sos, worN=f, fs=10_000.0)
    _, scipy_gain = signal.sosfreqz(signal.cheby1(*ANTI_ALIAS[:2], ANTI_ALIAS[2] / 10,
                                                  output='sos'), worN=f, fs=10_000.0)
    low = f <= 20.0
    assert np.abs(np.abs(gain[low]) - 1.0).max() < 1e-3
    assert np.abs(np.abs(gain) - 1.0).max() < 6e-3
    assert np.abs(scipy_gain[low]).max() < 1.0 - 4e-3
