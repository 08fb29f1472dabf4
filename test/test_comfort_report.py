"""Comfort report (text/JSON) and stamped series to a uniform grid."""

import json
import math

import numpy as np
import pytest

from seat_occupant_sim.comfort import evaluate
from seat_occupant_sim.comfort.report import comfort_report
from seat_occupant_sim.comfort.series import to_uniform


def ride(fs: float, seconds: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds * fs)) / fs
    return 0.8 * np.sin(2 * math.pi * 5.0 * t) + 0.2 * rng.standard_normal(t.size)


def test_report_holds_evaluate_figures_per_location_and_weighting():
    seat, head = ride(1000.0, 20.0, 1), ride(2000.0, 20.0, 2)
    report = comfort_report({'seat': (seat, 1000.0), 'head': (head, 2000.0)}, ('Wk', 'Wd'),
                            source='test')
    data = json.loads(report.to_json())
    assert set(data['locations']) == {'seat', 'head'}
    for location, (signal, fs) in {'seat': (seat, 1000.0), 'head': (head, 2000.0)}.items():
        assert data['sample_rates_hz'][location] == fs
        for weighting in ('Wk', 'Wd'):
            expected = evaluate(signal, fs, weighting)
            entry = data['locations'][location][weighting]
            for key in ('a_w', 'mtvv', 'vdv', 'crest_factor'):
                assert entry[key] == pytest.approx(getattr(expected, key), rel=1e-12)
            assert entry['comfort'] == list(expected.comfort)
    assert len(data['filters']) == 4 and not data['notes']
    text = report.format_text()
    assert 'seat' in text and 'head' in text and 'Wd' in text
    assert f'{evaluate(seat, 1000.0, "Wk").a_w:.3f}' in text


def test_low_rate_is_noted_and_nan_is_null():
    report = comfort_report({'seat': (ride(300.0, 5.0), 300.0), 'empty': (np.zeros(0), 300.0)})
    assert any('low sample rate for Wk at 300 Hz' in note for note in report.notes)
    data = json.loads(report.to_json())
    assert data['locations']['empty']['Wk']['a_w'] is None
    assert data['locations']['empty']['Wk']['comfort'] == []


def test_settle_is_applied():
    seat = ride(1000.0, 15.0)
    report = comfort_report({'seat': (seat, 1000.0)}, settle_s=5.0)
    fig = report.locations['seat'].figures['Wk']
    assert fig == evaluate(seat, 1000.0, 'Wk', settle_s=5.0) and fig.duration_s == 10.0


def test_uniform_stamps_pass_through_unchanged():
    stamps = 1_700_000_000_000_000_000 + np.arange(500) * 2_000_000      # 500 Hz
    values = np.random.default_rng(3).standard_normal(500)
    series = to_uniform(stamps, values)
    assert series.fs == pytest.approx(500.0) and series.notes == ()
    assert np.array_equal(series.samples, values) and series.start_ns == stamps[0]


def test_jitter_and_gaps_are_resampled_and_noted():
    rng = np.random.default_rng(4)
    nominal = np.arange(2000) * 1_000_000                               # 1 kHz
    stamps = nominal + rng.integers(-200_000, 200_000, nominal.size)
    stamps = np.delete(stamps, np.arange(1000, 1010))                   # a 10 ms gap
    values = np.sin(2 * math.pi * 3.0 * stamps * 1e-9)
    series = to_uniform(stamps, values)
    assert series.fs == pytest.approx(1000.0, rel=1e-3)
    assert any('gap' in note for note in series.notes)
    assert any('resampled' in note for note in series.notes)
    t = series.start_ns * 1e-9 + np.arange(series.samples.size) / series.fs
    assert np.abs(series.samples - np.sin(2 * math.pi * 3.0 * t)).max() < 2e-3


def test_bad_stamps_are_refused():
    with pytest.raises(ValueError, match='at least 2'):
        to_uniform(np.array([1]), np.array([0.0]))
    with pytest.raises(ValueError, match='increasing'):
        to_uniform(np.array([1, 3, 2]), np.zeros(3))
