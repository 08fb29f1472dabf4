"""Comfort prediction in the core: agreement with the sweep, with the comfort rule of the node
and the offline engine, live starts, batches and refused requests."""

import math

import numpy as np
import pytest

from seat_occupant_sim import contract
from seat_occupant_sim.comfort import evaluate
from seat_occupant_sim.comfort.substep_comfort import Decimator
from seat_occupant_sim.model import load_config_file, run_sweep, Simulator
from seat_occupant_sim.model.experiment import G_STANDARD
from seat_occupant_sim.model.simulator import SimState
from seat_occupant_sim.offline import rate_samples
from seat_occupant_sim.prediction import predict_comfort, PredictionError

RATE = 100.0


@pytest.fixture(scope='module')
def model():
    return load_config_file('config/occupant.yaml')


def sine(f_hz: float, amplitude: float, seconds: float, rate: float = RATE) -> np.ndarray:
    t = np.arange(round(seconds * rate) + 1) / rate
    return -amplitude * np.sin(2 * math.pi * f_hz * t)


def test_5_hz_1_g_at_100_hz_gives_the_sweeps_ratios(model):
    # At rest, with the heart paced as in the paper's experiment at 5 Hz (seat_hz = 5).
    start = SimState(0.0, (0.0,) * 12, (0.0,) * 6, 0.0, 5.0)
    prediction = predict_comfort(sine(5.0, G_STANDARD, 20.0), RATE, *model, start=start)
    sweep = run_sweep(*model, [5.0])
    candidate = prediction.candidates[0]
    assert np.allclose(candidate.peak_ratio, sweep.peak[0], rtol=0.01), \
        (candidate.peak_ratio, sweep.peak[0])
    assert np.allclose(candidate.rms_ratio, sweep.rms[0], rtol=0.01)
    assert prediction.duration_s == pytest.approx(20.0)
    assert candidate.seat_peak_m_s2 == pytest.approx(G_STANDARD, rel=1e-3)


def test_comfort_of_a_100_hz_series_is_the_substep_rule(model):
    seat = sine(4.0, 1.5, 10.0) + sine(11.0, 0.4, 10.0)
    prediction = predict_comfort(seat, RATE, *model)
    dt = model[1].dt
    assert prediction.analysis_rate_hz == pytest.approx(contract.COMFORT_ANALYSIS_RATE_HZ)
    # the seat's figures: its interpolant at every substep, decimated by SubstepComfort's
    # Decimator, rated by the comfort meters
    t = np.arange(1, prediction.steps + 1) * dt
    rows = np.interp(t, np.arange(seat.size) / RATE, seat)[:, np.newaxis]
    every = round(1.0 / (prediction.analysis_rate_hz * dt))
    decimated = Decimator(every, 1).process(rows)[:, 0]
    expected = evaluate(decimated, prediction.analysis_rate_hz, 'Wk')
    figures = prediction.candidates[0].comfort
    assert figures['seat'].a_w == pytest.approx(expected.a_w, rel=1e-9)
    assert figures['seat'].vdv == pytest.approx(expected.vdv, rel=1e-9)
    assert figures['head'].a_w > figures['seat'].a_w * 0.5 and figures['head'].comfort


def test_prediction_and_the_offline_engine_give_the_same_comfort(model):
    """The same 100 Hz series through predict_comfort and offline.rate_samples (the replay
    engine's rule, stamped samples): the same figures at seat, head and torso (to rounding)."""
    seat = sine(2.0, 1.2, 12.0) + sine(7.0, 0.6, 12.0)
    predicted = predict_comfort(seat, RATE, *model).candidates[0].comfort
    stamps = np.rint(np.arange(seat.size) / RATE * 1e9).astype(np.int64)
    offline, fs, problems = rate_samples([(stamps, seat)], *model)
    assert fs == pytest.approx(contract.COMFORT_ANALYSIS_RATE_HZ) and problems == []
    for location in contract.VERTICAL_LOCATIONS:
        for name in ('a_w', 'vdv', 'mtvv'):
            assert getattr(predicted[location], name) == pytest.approx(
                getattr(offline[location], name), rel=1e-6), (location, name)


def test_each_candidate_of_a_batch_is_what_it_gives_alone(model):
    seats = np.stack([sine(3.0, 2.0, 5.0), sine(8.0, 1.0, 5.0), np.zeros(501)])
    batch = predict_comfort(seats, RATE, *model)
    for seat, candidate in zip(seats, batch.candidates):
        alone = predict_comfort(seat, RATE, *model).candidates[0]
        np.testing.assert_array_equal(candidate.peak_ratio, alone.peak_ratio)
        assert candidate.comfort['head'].a_w == pytest.approx(alone.comfort['head'].a_w,
                                                              rel=1e-12)
    still = batch.candidates[2]
    assert np.isnan(still.peak_ratio).all() and still.seat_peak_m_s2 == 0.0


def test_live_start_differs_after_a_bump_and_agrees_once_settled(model):
    sim = Simulator(*model)
    bump = -3 * G_STANDARD * np.sin(math.pi * np.clip(np.arange(2001) / 2000, 0, 1))  # 0.1 s
    sim.advance(bump)
    candidate = sine(4.0, 1.0, 5.0)
    rest = predict_comfort(candidate, RATE, *model).candidates[0]
    after_bump = predict_comfort(candidate, RATE, *model, start=sim.state)
    assert after_bump.start_time_s == pytest.approx(sim.time)
    assert after_bump.candidates[0].peak_ratio[0] > 1.2 * rest.peak_ratio[0]
    sim.advance(np.zeros(2 * 300_000 + 1))           # 30 s with the seat still
    settled = predict_comfort(candidate, RATE, *model, start=sim.state).candidates[0]
    for body in (0, 2):                               # head and torso
        assert settled.peak_ratio[body] == pytest.approx(rest.peak_ratio[body], rel=0.01)
    assert settled.comfort['head'].a_w == pytest.approx(rest.comfort['head'].a_w, rel=0.01)


@pytest.mark.parametrize('seat, rate, weighting, reason', [
    (np.zeros((0, 100)), RATE, 'Wk', 'no candidate'),
    ([[0.0] * 100, [0.0] * 99], RATE, 'Wk', 'differ in length'),
    (np.r_[np.zeros(50), math.nan, np.zeros(50)], RATE, 'Wk', 'sample 50 is not finite'),
    (np.zeros(101), 1e6, 'Wk', 'sample rate must be'),
    (np.zeros(101), math.nan, 'Wk', 'sample rate must be'),
    (np.zeros(3), RATE, 'Wk', 'must cover'),
    (np.zeros(200 * 100 + 1), RATE, 'Wk', 'must cover'),
    (np.zeros((100, 1001)), RATE, 'Wk', 'over the budget'),
    (np.zeros((300, 11)), RATE, 'Wk', 'at most 256'),
    (np.full(101, 1e4), RATE, 'Wk', 'beyond'),
    (np.zeros(101), RATE, 'Wd', 'not one for vertical'),
])
def test_bad_requests_are_refused_with_the_reason(model, seat, rate, weighting, reason):
    with pytest.raises(PredictionError, match=reason):
        predict_comfort(seat, rate, *model, weighting=weighting)
