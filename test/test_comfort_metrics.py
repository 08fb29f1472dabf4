"""ISO 2631-1 metrics: closed forms for sinusoids, independent references, streaming = batch."""

import math

import numpy as np
import pytest
from scipy import signal

from seat_occupant_sim.comfort import (AXIS_FACTORS, comfort_reactions, ComfortMeter,
                                       ComfortMeterBank, digital_response, evaluate, weight,
                                       weighting_magnitude, vibration_total)

FS = 1000.0
SETTLE_S = 10.0


def tone(f_hz: float, duration_s: float, amplitude: float = 1.0, fs: float = FS) -> np.ndarray:
    t = np.arange(round((SETTLE_S + duration_s) * fs)) / fs
    return amplitude * np.sin(2.0 * math.pi * f_hz * t)


@pytest.mark.parametrize('name, f_hz', [('Wk', 1.0), ('Wk', 4.0), ('Wk', 16.0), ('Wd', 2.0),
                                         ('Wb', 8.0), ('Wc', 5.0), ('We', 1.0), ('Wj', 10.0)])
def test_sinusoid_closed_forms(name, f_hz):
    duration, amplitude = 20.0, 1.7
    fig = evaluate(tone(f_hz, duration, amplitude), FS, name, settle_s=SETTLE_S)
    a_w = weighting_magnitude(name, np.array([f_hz]))[0] * amplitude / math.sqrt(2.0)
    # Against the analogue |W|; the digital filter is within 0.05 % below 16 Hz at 1 kHz.
    assert fig.a_w == pytest.approx(a_w, rel=5e-4)
    assert fig.duration_s == pytest.approx(duration)
    assert fig.crest_factor == pytest.approx(math.sqrt(2.0), rel=1e-3)
    # A whole number of cycles per 1 s window: the running RMS is flat at a_w.
    assert fig.mtvv == pytest.approx(fig.a_w, rel=1e-6)
    assert fig.running_rms == pytest.approx(fig.a_w, rel=1e-6)
    assert fig.vdv == pytest.approx(fig.a_w * math.sqrt(2.0) * (3.0 * duration / 8.0) ** 0.25,
                                    rel=1e-6)
    assert fig.msdv == pytest.approx(fig.a_w * math.sqrt(duration), rel=1e-9)
    assert fig.mtvv_ratio == pytest.approx(1.0, rel=1e-6)
    assert fig.vdv_ratio == pytest.approx(math.sqrt(2.0) * (3.0 / 8.0) ** 0.25, rel=1e-6)
    assert not (fig.mtvv_needed or fig.vdv_needed or fig.crest_factor_high)


def test_sinusoid_uses_digital_response_exactly():
    """Where the digital filter departs from the analogue (40 Hz at 1 kHz), a_w follows it."""
    fig = evaluate(tone(40.0, 10.0), FS, 'Wk', settle_s=SETTLE_S)
    digital = abs(digital_response('Wk', FS, np.array([40.0]))[0]) / math.sqrt(2.0)
    assert fig.a_w == pytest.approx(digital, rel=1e-6)


def test_vdv_is_not_normalised_by_time():
    short = evaluate(tone(4.0, 10.0), FS, 'Wk', settle_s=SETTLE_S)
    long = evaluate(tone(4.0, 160.0), FS, 'Wk', settle_s=SETTLE_S)
    assert long.vdv / short.vdv == pytest.approx(16.0 ** 0.25, rel=1e-6)
    assert long.a_w == pytest.approx(short.a_w, rel=1e-6)


def test_weighted_crest_factor_differs_from_raw_one():
    """The crest factor is of the weighted signal: a 1 Hz + 40 Hz mix shows it."""
    t = np.arange(round(30 * FS)) / FS
    x = np.sin(2 * math.pi * 1.0 * t) + 3.0 * np.sin(2 * math.pi * 40.0 * t + 0.3)
    weighted = weight(x, FS, 'Wk')[round(SETTLE_S * FS):]
    expected = np.abs(weighted).max() / np.sqrt(np.mean(weighted ** 2))
    raw = np.abs(x).max() / np.sqrt(np.mean(x ** 2))
    fig = evaluate(x, FS, 'Wk', settle_s=SETTLE_S)
    assert fig.crest_factor == pytest.approx(expected, rel=1e-9)
    assert abs(fig.crest_factor - raw) > 0.05


def random_ride(seconds: float, fs: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(round(seconds * fs))
    shocks = rng.integers(0, x.size, 5)
    x[shocks] += 40.0
    return x


def test_metrics_against_direct_formulas():
    fs = 500.0
    x = random_ride(20.0, fs, 1)
    fig = evaluate(x, fs, 'Wk')
    a = weight(x, fs, 'Wk')
    n = round(fs)
    moving = np.convolve(a ** 2, np.ones(n))[:a.size] / n        # zero history before start
    alpha = math.exp(-1.0 / fs)
    exponential = signal.lfilter([1.0 - alpha], [1.0, -alpha], a ** 2)
    assert fig.a_w == pytest.approx(np.sqrt(np.mean(a ** 2)), rel=1e-12)
    assert fig.vdv == pytest.approx(np.sum(a ** 4 / fs) ** 0.25, rel=1e-12)
    assert fig.peak == pytest.approx(np.abs(a).max(), rel=1e-15)
    assert fig.mtvv == pytest.approx(np.sqrt(moving.max()), rel=1e-9)
    assert fig.running_rms == pytest.approx(np.sqrt(moving[-1]), rel=1e-9)
    assert fig.mtvv_exp == pytest.approx(np.sqrt(exponential.max()), rel=1e-12)
    assert fig.running_rms_exp == pytest.approx(np.sqrt(exponential[-1]), rel=1e-12)
    assert fig.vdv_ratio == pytest.approx(fig.vdv / (fig.a_w * 20.0 ** 0.25), rel=1e-12)
    # Shocks: the ratios flag that the basic method is not enough.
    assert fig.mtvv_needed and fig.vdv_needed and fig.crest_factor_high


def test_streaming_equals_batch():
    fs = 2000.0
    x = random_ride(30.0, fs, 2)
    batch = evaluate(x, fs, 'Wk')
    meter = ComfortMeter('Wk', fs)
    rng = np.random.default_rng(5)
    cuts = np.sort(rng.integers(0, x.size, 400))
    for piece in np.split(x, cuts):
        meter.update(piece)
    stream = meter.figures()
    for key in ('a_w', 'running_rms', 'mtvv', 'vdv', 'crest_factor', 'peak', 'msdv',
                'running_rms_exp', 'mtvv_exp', 'mtvv_ratio', 'vdv_ratio', 'duration_s'):
        assert getattr(stream, key) == pytest.approx(getattr(batch, key), rel=1e-11), key
    assert stream.comfort == batch.comfort and stream.sample_count == x.size


def test_long_run_at_10khz_small_blocks():
    """The node's use: 50-sample blocks at 10 kHz for a minute; the window sum stays exact."""
    fs = 10000.0
    x = 0.3 * np.random.default_rng(6).standard_normal(round(60 * fs))
    x[:round(fs)] *= 30.0                          # a loud first second, then quiet
    meter = ComfortMeter('Wk', fs)
    for piece in x.reshape(-1, 50):
        meter.update(piece)
    stream, batch = meter.figures(), evaluate(x, fs, 'Wk')
    tail = weight(x, fs, 'Wk')[-round(fs):]
    assert stream.running_rms == pytest.approx(np.sqrt(np.mean(tail ** 2)), rel=1e-9)
    assert stream.mtvv == pytest.approx(batch.mtvv, rel=1e-11)
    assert stream.a_w == pytest.approx(batch.a_w, rel=1e-11)


def test_bank_equals_single_meters():
    fs = 1000.0
    x = np.column_stack([random_ride(12.0, fs, seed) for seed in (7, 8, 9)])
    bank = ComfortMeterBank('Wd', fs, 3)
    for piece in np.array_split(x, 37):
        bank.update(piece)
    for column, fig in zip(x.T, bank.figures()):
        single = evaluate(column, fs, 'Wd')
        assert fig.a_w == pytest.approx(single.a_w, rel=1e-12)
        assert fig.mtvv == pytest.approx(single.mtvv, rel=1e-11)
        assert fig.vdv == pytest.approx(single.vdv, rel=1e-12)


def test_reset_keep_history_equals_settle():
    x = tone(2.0, 5.0)
    meter = ComfortMeter('Wk', FS)
    meter.update(x[:round(SETTLE_S * FS)])
    meter.reset(keep_history=True)
    meter.update(x[round(SETTLE_S * FS):])
    assert meter.figures() == evaluate(x, FS, 'Wk', settle_s=SETTLE_S)
    meter.reset()
    meter.update(x)
    assert meter.figures() == evaluate(x, FS, 'Wk')


def test_empty_and_zero_signals():
    empty = ComfortMeter('Wk', FS).figures()
    assert math.isnan(empty.a_w) and math.isnan(empty.vdv) and empty.duration_s == 0.0
    assert empty.comfort == ()
    zero = evaluate(np.zeros(2000), FS, 'Wk')
    assert zero.a_w == 0.0 and zero.vdv == 0.0 and math.isnan(zero.crest_factor)
    assert zero.comfort == ('not uncomfortable',)


def test_bad_blocks_are_refused():
    meter = ComfortMeter('Wk', FS)
    with pytest.raises(ValueError, match='NaN'):
        meter.update(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match='1-D'):
        meter.update(np.zeros((3, 2)))
    with pytest.raises(ValueError, match='shape'):
        ComfortMeterBank('Wk', FS, 2).update(np.zeros((3, 3)))
    with pytest.raises(ValueError, match='too low'):
        ComfortMeter('Wk', 100.0)


@pytest.mark.parametrize('a_w, reactions', [
    (0.0, ('not uncomfortable',)),
    (0.314, ('not uncomfortable',)),
    (0.315, ('a little uncomfortable',)),
    (0.55, ('a little uncomfortable', 'fairly uncomfortable')),
    (0.7, ('fairly uncomfortable',)),
    (0.9, ('fairly uncomfortable', 'uncomfortable')),
    (1.1, ('uncomfortable',)),
    (1.4, ('uncomfortable', 'very uncomfortable')),
    (1.8, ('very uncomfortable',)),
    (2.2, ('very uncomfortable', 'extremely uncomfortable')),
    (3.0, ('extremely uncomfortable',)),
    (math.nan, ()),
])
def test_annex_c_reactions(a_w, reactions):
    assert comfort_reactions(a_w) == reactions


def test_evaluate_reports_comfort_of_a_w():
    # 1.0 m/s² RMS weighted at 6.3 Hz through Wk: "uncomfortable" only.
    f = 6.3
    amplitude = math.sqrt(2.0) / weighting_magnitude('Wk', np.array([f]))[0]
    t = np.arange(round(20 * FS)) / FS
    fig = evaluate(amplitude * np.sin(2 * math.pi * f * t), FS, 'Wk', settle_s=5.0)
    assert fig.a_w == pytest.approx(1.0, rel=2e-3)
    assert fig.comfort == ('uncomfortable',) and fig.comfort_text == 'uncomfortable'


def test_vibration_total():
    assert vibration_total({'x': 0.3, 'y': 0.4, 'z': 1.2}) == pytest.approx(1.3)
    health = vibration_total({'x': 1.0, 'y': 0.0, 'z': 1.0}, 'seat_health')
    assert health == pytest.approx(math.sqrt(1.4 ** 2 + 1.0))
    back = {f.axis: (f.weighting, f.k) for f in AXIS_FACTORS['seat_back_comfort']}
    assert back == {'x': ('Wc', 0.8), 'y': ('Wd', 0.5), 'z': ('Wd', 0.4)}
    with pytest.raises(ValueError, match='rx'):
        vibration_total({'rx': 1.0})
    with pytest.raises(ValueError, match='unknown situation'):
        vibration_total({'x': 1.0}, 'lying')
