"""RunningRatios on synthetic sinusoids (closed form), window edges and window changes."""

import math

import numpy as np
import pytest

from seat_occupant_sim.model.running_ratios import RunningRatios

DT = 1e-4
N = 50                                   # substeps per tick: a 200 Hz node at dt = 1e-4 s


def feed(ratios, t0, duration_s, seat_amplitude, body_amplitudes, f_hz=5.0, phases=None):
    """Sinusoidal seat and bodies, tick by tick; returns the end time."""
    body_amplitudes = np.asarray(body_amplitudes, dtype=float)
    phases = np.zeros(body_amplitudes.size) if phases is None else np.asarray(phases)
    w = 2 * math.pi * f_hz
    ticks = int(round(duration_s / (N * DT)))
    for k in range(ticks):
        t = t0 + (k * N + np.arange(1, N + 1)) * DT
        seat = seat_amplitude * np.sin(w * t)
        body = body_amplitudes * np.sin(w * t[:, None] + phases)
        ratios.update(t[-1], seat, body)
    return t0 + ticks * N * DT


def test_steady_sinusoids_give_the_closed_form_ratios():
    ratios = RunningRatios(window_s=1.0)
    amplitudes = np.array([11.0, 10.5, 10.0, 9.0, 8.0, 7.0])
    feed(ratios, 0.0, 3.0, 9.80665, amplitudes, phases=np.linspace(0.0, 2.0, 6))
    expected = amplitudes / 9.80665
    np.testing.assert_allclose(ratios.peak(), expected, rtol=1e-5)
    np.testing.assert_allclose(ratios.rms(), expected, rtol=1e-9)   # whole cycles
    assert ratios.seat_peak == pytest.approx(9.80665, rel=1e-5)
    assert ratios.seat_rms == pytest.approx(9.80665 / math.sqrt(2), rel=1e-9)
    assert ratios.sample_count == 10_000
    assert ratios.definition == 'sliding_window_abs_accel'


def test_the_window_covers_whole_ticks_ending_within_it():
    ratios = RunningRatios(window_s=0.0123)
    feed(ratios, 0.0, 0.1, 1.0, np.ones(6))
    assert ratios.sample_count == 3 * N
    shorter = RunningRatios(window_s=0.001)        # shorter than a tick: the newest tick
    feed(shorter, 0.0, 0.1, 1.0, np.ones(6))
    assert shorter.sample_count == N


def test_window_change_applies_to_kept_history_and_then_fills():
    ratios = RunningRatios(window_s=0.5, body_count=2)
    t = feed(ratios, 0.0, 1.0, 1.0, [2.0, 2.0])
    t = feed(ratios, t, 1.0, 1.0, [1.0, 0.5])
    np.testing.assert_allclose(ratios.peak(), [1.0, 0.5], rtol=1e-5)
    ratios.set_window(3.0)                      # older history was not kept
    assert ratios.sample_count == 5000
    np.testing.assert_allclose(ratios.peak(), [1.0, 0.5], rtol=1e-5)
    feed(ratios, t, 1.0, 1.0, [3.0, 0.25])
    assert ratios.sample_count == 15_000        # the window fills as time goes on
    np.testing.assert_allclose(ratios.peak(), [3.0, 0.5], rtol=1e-5)
    expected_rms = np.sqrt((np.array([1.0, 0.5])**2 * 0.5 + np.array([3.0, 0.25])**2) / 1.5)
    np.testing.assert_allclose(ratios.rms(), expected_rms, rtol=1e-9)
    ratios.set_window(0.2)                      # shrinking applies at once
    assert ratios.sample_count == 2000
    np.testing.assert_allclose(ratios.peak(), [3.0, 0.25], rtol=1e-5)


def test_many_ticks_through_buffer_growth_and_compaction():
    ratios = RunningRatios(window_s=2.0)
    t = feed(ratios, 0.0, 10.0, 2.0, np.full(6, 1.0))
    feed(ratios, t, 2.0, 2.0, np.full(6, 3.0))
    np.testing.assert_allclose(ratios.peak(), 1.5, rtol=1e-5)
    assert ratios.sample_count == 20_000


def test_no_data_or_a_seat_at_rest_gives_nan_not_a_number_that_looks_real():
    ratios = RunningRatios(window_s=1.0)
    assert np.all(np.isnan(ratios.peak())) and ratios.sample_count == 0
    ratios.update(0.005, np.zeros(N), np.ones((N, 6)))
    assert np.all(np.isnan(ratios.peak())) and np.all(np.isnan(ratios.rms()))
    assert ratios.seat_peak == 0.0


def test_model_reset_time_going_back_starts_the_history_afresh():
    ratios = RunningRatios(window_s=1.0)
    feed(ratios, 0.0, 1.0, 1.0, np.full(6, 5.0))
    feed(ratios, 0.0, 0.1, 1.0, np.full(6, 2.0))
    np.testing.assert_allclose(ratios.peak(), 2.0, rtol=1e-4)
    assert ratios.sample_count == 1000
    ratios.reset()
    assert ratios.sample_count == 0


def test_ticks_at_once_give_what_tick_by_tick_updates_and_figures_give():
    """update_ticks (the offline engine's one compiled call per block) against update() and
    the figures per tick, to the bit: uneven ticks, a seat at rest (NaN), buffer growth,
    time going back."""
    rng = np.random.default_rng(5)
    lengths = rng.integers(1, 40, size=300)
    bounds = np.concatenate(([0], np.cumsum(lengths)))
    t_ends = np.cumsum(lengths) * DT
    t_ends[200:] -= 0.5 * t_ends[200]                # a model reset: time goes back
    seat = rng.normal(size=bounds[-1])
    seat[bounds[40]:bounds[60]] = 0.0                # seat at rest over a whole window
    body = rng.normal(scale=rng.uniform(0.1, 10.0, size=6), size=(bounds[-1], 6))
    one, many = RunningRatios(window_s=0.01), RunningRatios(window_s=0.01)
    expected = {name: [] for name in ('peak', 'rms', 'seat_peak', 'seat_rms', 'sample_count')}
    for i in range(t_ends.size):
        one.update(t_ends[i], seat[bounds[i]:bounds[i + 1]], body[bounds[i]:bounds[i + 1]])
        for name, values in expected.items():
            values.append(getattr(one, name)() if name in ('peak', 'rms')
                          else getattr(one, name))
    parts = [many.update_ticks(t_ends[a:b], bounds[a:b + 1] - bounds[a],
                               seat[bounds[a]:bounds[b]], body[bounds[a]:bounds[b]])
             for a, b in ((0, 150), (150, 151), (151, 300))]
    got = {name: np.concatenate([getattr(part, name) for part in parts]) for name in expected}
    assert np.isnan(got['peak'][59]).all() and np.isnan(got['rms'][59]).all()
    assert got['sample_count'][100] > lengths[100]       # windows of several ticks
    for name, values in expected.items():
        np.testing.assert_array_equal(got[name], np.array(values), err_msg=name)
    np.testing.assert_array_equal(many.rms(), one.rms())
    assert many.sample_count == one.sample_count


def test_refuses_mismatched_shapes_and_bad_windows():
    ratios = RunningRatios(window_s=1.0)
    with pytest.raises(ValueError, match='body_acc'):
        ratios.update(0.1, np.zeros(5), np.zeros((4, 6)))
    with pytest.raises(ValueError, match='window_s'):
        ratios.set_window(0.0)
    with pytest.raises(ValueError, match='bounds'):
        ratios.update_ticks(np.array([0.1, 0.2]), np.array([0, 3, 3]), np.zeros(3),
                            np.zeros((3, 6)))


def test_steady_5_hz_through_the_model_converges_to_the_sweeps_ratios():
    from dataclasses import replace

    from seat_occupant_sim.model import IntegrationParams, load_preset, run_sweep, Simulator
    from seat_occupant_sim.seat_motion import Sinusoid
    preset = load_preset('muksian_nash_1974')
    params = replace(preset, heartbeat=replace(preset.heartbeat, enabled=False),
                     diaphragm=replace(preset.diaphragm, enabled=False))
    integration = IntegrationParams()
    sweep = run_sweep(params, integration, [5.0])
    sim = Simulator(params, integration)
    source = Sinusoid(5.0, 1.0)
    ratios = RunningRatios(window_s=1.0)
    offsets = 0.5 * sim.dt * np.arange(2 * N + 1)
    for _ in range(800):                                   # 4 s; settled after ~3 s
        seat = source.acceleration(sim.time + offsets)
        body = sim.advance(seat)
        ratios.update(sim.time, seat[2::2], body)
    assert ratios.peak()[0] == pytest.approx(sweep.peak[0, 0], rel=0.01)
    np.testing.assert_allclose(ratios.peak(), sweep.peak[0], rtol=0.01)
    np.testing.assert_allclose(ratios.rms(), sweep.rms[0], rtol=0.01)
