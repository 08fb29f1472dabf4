"""simulate_samples against the real Simulator: the sweep at 5 Hz, a direct run, bad logs."""

import tracemalloc
from dataclasses import replace

import numpy as np
import pytest

from seat_occupant_sim.model import IntegrationParams, load_preset, run_sweep, Simulator
from seat_occupant_sim.offline.driver import simulate_samples
from seat_occupant_sim.seat_motion import SampleStream, SeatFrame, SeatIntegrator, Sinusoid
from seat_occupant_sim.seat_motion.seat_position import SeatPosition

T0 = 1_700_000_000_000_000_000
MS = 1_000_000


@pytest.fixture(scope='module')
def params():
    preset = load_preset('muksian_nash_1974')
    return replace(preset, heartbeat=replace(preset.heartbeat, enabled=False),
                   diaphragm=replace(preset.diaphragm, enabled=False))


@pytest.fixture(scope='module')
def integration():
    return IntegrationParams()


@pytest.fixture
def sim(params, integration):
    return Simulator(params, integration)


def sampled(source, duration_s, rate_hz=1000.0, jitter=0.0, seed=0):
    """Stamps (ns) and values of a source sampled at rate_hz with optional stamp jitter."""
    period_ns = 1e9 / rate_hz
    rng = np.random.default_rng(seed)
    count = int(duration_s * rate_hz)
    offsets = np.arange(count) * period_ns + jitter * period_ns * rng.uniform(-0.5, 0.5, count)
    stamps = T0 + np.rint(offsets).astype(np.int64)
    return stamps, source.acceleration((stamps - T0) * 1e-9)


def chunked(stamps, values, size):
    return [(stamps[i:i + size], values[i:i + size]) for i in range(0, stamps.size, size)]


def joined(responses, field):
    return np.concatenate([getattr(r, field) for r in responses])


def test_a_sampled_5_hz_sinusoid_reproduces_the_sweeps_head_ar(sim, params, integration):
    stamps, values = sampled(Sinusoid(5.0, 1.0), 5.0)
    run = simulate_samples(sim, chunked(stamps, values, 777))
    responses = list(run)
    assert run.problems == []
    t = (joined(responses, 't_ns') - T0) * 1e-9
    np.testing.assert_array_equal(joined(responses, 't_ns'), stamps)
    late = t > 4.0                                      # settled (~3 s), one whole second
    head = joined(responses, 'acceleration')[late, 0]
    seat = joined(responses, 'seat_acceleration')[late]
    sweep = run_sweep(params, integration, [5.0])
    assert np.max(np.abs(head)) / np.max(np.abs(seat)) == pytest.approx(sweep.peak[0, 0],
                                                                        rel=0.01)


def test_every_state_equals_a_direct_run_on_the_interpolated_grid(params, integration):
    stamps, values = sampled(Sinusoid(7.0, 0.8), 0.6, rate_hz=500.0, jitter=0.6, seed=2)
    responses = list(simulate_samples(Simulator(params, integration),
                                      chunked(stamps, values, 64)))
    direct = Simulator(params, integration)
    dt = direct.dt
    stream = SampleStream(origin_ns=int(stamps[0]), stale_after_s=0.1)
    stream.extend(stamps, values)
    grid = np.rint((stamps - stamps[0]) * 1e-9 / dt).astype(np.int64)
    k = 0
    integrator = SeatIntegrator(dt)
    rel_d, rel_v, acc, seat_v = [], [], [], [0.0]
    for target in grid:
        if target > k:
            seat = stream.values_at((k + 0.5 * np.arange(2 * (target - k) + 1)) * dt)
            body = direct.advance(seat)[-1].copy()
            seat_v.append(integrator.update(seat)[0][-1])
            k = int(target)
        else:
            body = direct.relative_acceleration + values[0]
        rel_d.append(direct.displacement)
        rel_v.append(direct.velocity)
        acc.append(body)
    np.testing.assert_allclose(joined(responses, 'relative_displacement'), rel_d,
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(joined(responses, 'acceleration'), acc, rtol=0, atol=1e-12)
    np.testing.assert_allclose(joined(responses, 'seat_velocity'), seat_v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(joined(responses, 'velocity'),
                               np.array(rel_v) + np.array(seat_v)[:, None], rtol=0, atol=1e-12)
    state_t = joined(responses, 'state_t_ns')
    assert np.max(np.abs(state_t - stamps)) <= 0.5 * dt * 1e9 + 1


def test_chunking_does_not_change_the_answer(params, integration):
    stamps, values = sampled(Sinusoid(3.0, 0.5), 1.0, rate_hz=400.0, jitter=0.3)
    results = []
    for size in (1, 37, 10_000):
        responses = list(simulate_samples(Simulator(params, integration),
                                          chunked(stamps, values, size)))
        results.append(joined(responses, 'displacement'))
    np.testing.assert_array_equal(results[0], results[1])
    np.testing.assert_array_equal(results[0], results[2])


def test_impossible_samples_are_dropped_reported_and_never_reach_the_model(params,
                                                                           integration):
    stamps, values = sampled(Sinusoid(4.0, 0.5), 0.5, rate_hz=200.0)
    clean = list(simulate_samples(Simulator(params, integration), [(stamps, values)]))
    bad_t = np.insert(stamps, [10, 20, 30, 40, 40],
                      [stamps[9], stamps[20] + 1, stamps[25], stamps[39] + 2, stamps[39] + 3])
    bad_a = np.insert(values, [10, 20, 30, 40, 40], [0.1, np.nan, 0.2, 1e6, -np.inf])
    run = simulate_samples(Simulator(params, integration), chunked(bad_t, bad_a, 13))
    dirty = list(run)
    np.testing.assert_array_equal(joined(dirty, 't_ns'), stamps)
    np.testing.assert_array_equal(joined(dirty, 'displacement'), joined(clean, 'displacement'))
    assert 'dropped 2 samples with non-finite acceleration (e.g. row 21 ' in run.problems[0]
    assert run.problems[1].startswith('dropped 1 sample with an axis of |acceleration| above '
                                      '200 m/s^2 (e.g. row 43 ')
    assert run.problems[2:] == [
        'dropped 1 sample with a duplicated stamp (the first was kept) (e.g. row 10 at '
        't=0.0450 s)',
        'dropped 1 sample with a stamp older than an earlier sample (e.g. row 32 at t=0.1250 s)']
    answered = joined(dirty, 'row')                      # each answer's row in what was fed
    np.testing.assert_array_equal(bad_t[answered], stamps)


def test_a_gap_puts_the_seat_at_rest_and_the_occupant_settles(params, integration):
    stamps, values = sampled(Sinusoid(5.0, 1.0), 4.0)
    keep = ((stamps - T0) < 1500 * MS) | ((stamps - T0) >= 3500 * MS)     # 2 s without data
    stamps, values = stamps[keep], values[keep]
    run = simulate_samples(Simulator(params, integration), [(stamps, values)])
    responses = list(run)
    assert run.problems == ['gap of 2.001 s after t = 1.4990 s: seat held 0.5 s, then at rest']
    after = np.searchsorted(joined(responses, 't_ns'), T0 + 3500 * MS)
    moving = np.max(np.abs(joined(responses, 'relative_displacement')[after - 1]))
    settled = np.max(np.abs(joined(responses, 'relative_displacement')[after]))
    assert settled < 0.03 * moving                       # 2 s at rest: the occupant settled
    held = simulate_samples(Simulator(params, integration), [(stamps, values)],
                            stale_policy='hold')
    responses = list(held)
    assert 'then held' in held.problems[0]
    sagging = np.max(np.abs(joined(responses, 'relative_displacement')[after]))
    assert sagging > 10 * settled                        # a held acceleration is a load


def test_a_very_long_gap_restarts_the_model_like_a_fresh_run(params, integration):
    first_t, first_a = sampled(Sinusoid(5.0, 1.0), 0.5)
    second_t, second_a = sampled(Sinusoid(6.0, 0.5), 0.5, seed=1)
    second_t = second_t + 3600 * 10**9
    run = simulate_samples(Simulator(params, integration),
                           [(first_t, first_a), (second_t, second_a)])
    responses = list(run)
    assert len(run.problems) == 1 and 'model restarted at rest' in run.problems[0]
    fresh = list(simulate_samples(Simulator(params, integration), [(second_t, second_a)]))
    tail = joined(responses, 'displacement')[first_t.size:]
    np.testing.assert_array_equal(tail, joined(fresh, 'displacement'))


def test_an_empty_log_is_reported(sim):
    run = simulate_samples(sim, [(np.array([], dtype=np.int64), np.array([]))])
    assert list(run) == []
    assert run.problems == ['no valid sample in the log']


def test_memory_stays_flat_in_the_log_length(params, integration):
    def chunks(duration_s):
        for k in range(int(duration_s)):                  # one 1 kHz second per chunk
            stamps = T0 + (k * 1000 + np.arange(1000, dtype=np.int64)) * MS
            yield stamps, np.sin(2 * np.pi * 5.0 * (stamps - T0) * 1e-9)

    peaks = []
    for duration_s in (2.0, 12.0):
        sim = Simulator(params, integration)
        tracemalloc.start()
        for _ in simulate_samples(sim, chunks(duration_s)):
            pass
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < 1.5 * peaks[0]


def test_substeps_per_batch_are_bounded_at_a_low_input_rate(params, integration):
    """A 100 Hz chunk of 2000 samples spans 200 000 substeps: held at once, an hour's chunks
    made memory grow with the rate's gap; split, the batches give the unsplit states."""
    from seat_occupant_sim.offline.seat_grid import MAX_BATCH_SUBSTEPS
    stamps, accel = sampled(Sinusoid(4.0, 1.0), 20.0, rate_hz=100.0)
    split = list(simulate_samples(Simulator(params, integration), [(stamps, accel)],
                                  substeps=True))
    whole = list(simulate_samples(Simulator(params, integration), [(stamps, accel)]))
    assert len(split) > 1
    assert all(len(r.substeps) <= MAX_BATCH_SUBSTEPS for r in split)
    steps = round((stamps[-1] - stamps[0]) * 1e-9 / integration.dt)
    assert sum(len(r.substeps) for r in split) == steps
    for field in ('state_t_ns', 'acceleration', 'relative_displacement', 'seat_velocity'):
        assert np.array_equal(joined(split, field), joined(whole, field)), field


def test_seat_motion_made_ahead_on_its_thread_gives_every_answer_bit_for_bit(params,
                                                                             integration):
    """prepare_ahead: the readings cleaned, moved to the seat and levelled on a thread of
    their own, pieces ahead of the model, give what the driver gives in line: six-axis
    readings with gravity (the vertical searched for), a bad sample, a gap long enough to
    restart the model (a new segment origin, which the seat's rotation streams follow)."""
    stamps, vertical = sampled(Sinusoid(4.0, 1.2), 40.0, jitter=0.3, seed=5)
    stamps[25_000:] += 12_000_000_000                   # 12 s without samples: a restart
    rng = np.random.default_rng(6)
    readings = np.column_stack([0.3 * rng.standard_normal(stamps.size),
                                0.2 * rng.standard_normal(stamps.size), vertical + 9.80665,
                                0.05 * rng.standard_normal((stamps.size, 3))])
    readings[1234, 2] = np.nan

    def answers(ahead: int):
        run = simulate_samples(Simulator(params, integration), chunked(stamps, readings, 7000),
                               frame=SeatFrame('auto'),
                               position=SeatPosition((0.4, 0.3, 0.0)),
                               substeps=True, prepare_ahead=ahead)
        responses = [(r, r.substeps.rows()) for r in run]
        return run, responses
    (in_line, expected), (ahead, got) = answers(0), answers(3)
    assert len(got) == len(expected) > 5
    for (r, rows), (e, e_rows) in zip(got, expected):
        for name in ('t_ns', 'row', 'state_t_ns', 'seat_acceleration', 'acceleration',
                     'displacement', 'velocity', 'seat_displacement'):
            np.testing.assert_array_equal(getattr(r, name), getattr(e, name))
        np.testing.assert_array_equal(rows, e_rows)
    assert ahead.problems == in_line.problems
    assert any('model restarted' in p for p in ahead.problems)
    assert ahead.frame.describe() == in_line.frame.describe()


def test_substep_rows_put_the_blocks_together_column_by_column():
    """Substeps.rows: the seat, the rated bodies, the floor under a seat, then the streams,
    block after block; ``columns`` keeps the first of them (what a replay rates)."""
    from seat_occupant_sim.comfort.substep_comfort import COMFORT_BODIES
    from seat_occupant_sim.offline.driver import SubstepBlock, Substeps
    rng = np.random.default_rng(8)
    blocks = [SubstepBlock(rng.standard_normal(m), rng.standard_normal((m, 6)),
                           rng.standard_normal(m), np.asfortranarray(rng.standard_normal((m, 2))))
              for m in (5, 3)]
    width = 1 + len(COMFORT_BODIES) + 1 + 2
    substeps = Substeps(tuple(blocks), width)
    expected = np.vstack([np.column_stack([b.seat, b.bodies[:, list(COMFORT_BODIES)], b.floor,
                                           b.streams]) for b in blocks])
    assert len(substeps) == 8
    assert np.array_equal(substeps.rows(), expected)
    assert substeps.rows().flags.f_contiguous
    for columns in range(1, width + 1):
        assert np.array_equal(substeps.rows(columns), expected[:, :columns]), columns
