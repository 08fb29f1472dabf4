"""Comfort prediction in the core: agreement with the sweep and the comfort meters, live starts,
batches, the analysis rate and refused requests."""

import math

import numpy as np
import pytest

from seat_occupant_sim.comfort import evaluate
from seat_occupant_sim.comfort.digital import filter_error, minimum_sample_rate
from seat_occupant_sim.comfort.report import ACCURACY_WARNING
from seat_occupant_sim.model import load_config_file, run_sweep, Simulator
from seat_occupant_sim.model.experiment import G_STANDARD
from seat_occupant_sim.model.simulator import SimState
from seat_occupant_sim.prediction import predict_comfort, PredictionError
from seat_occupant_sim.prediction.contract import analysis_decimation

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


def test_comfort_of_a_100_hz_series_is_rated_at_the_analysis_rate(model):
    seat = sine(4.0, 1.5, 10.0) + sine(11.0, 0.4, 10.0)
    prediction = predict_comfort(seat, RATE, *model)
    fs = prediction.analysis_rate_hz
    assert fs >= minimum_sample_rate('Wk') and filter_error('Wk', fs)[0] <= ACCURACY_WARNING
    # the seat's figures are those of its interpolant sampled at fs, rated by the comfort meters
    t = np.arange(1, math.floor(prediction.duration_s * fs + 1e-9) + 1) / fs
    expected = evaluate(np.interp(t, np.arange(seat.size) / RATE, seat), fs, 'Wk')
    figures = prediction.candidates[0].comfort
    assert figures['seat'].a_w == pytest.approx(expected.a_w, rel=1e-9)
    assert figures['seat'].vdv == pytest.approx(expected.vdv, rel=1e-9)
    assert figures['head'].a_w > figures['seat'].a_w * 0.5 and figures['head'].comfort


def test_analysis_rate_is_the_slowest_accurate_whole_substep_rate():
    dt = 1e-4
    k = analysis_decimation('Wk', dt, RATE)
    assert filter_error('Wk', 1.0 / (k * dt))[0] <= ACCURACY_WARNING
    assert filter_error('Wk', 1.0 / ((k + 1) * dt))[0] > ACCURACY_WARNING
    assert 1.0 / (analysis_decimation('Wf', dt, RATE) * dt) >= RATE  # never below the input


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
