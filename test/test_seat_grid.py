"""SeatGrid (the offline driver's seat motion on the model's grid) against the rules it
applies, taken whole: the stream rule on each segment's every sample, one seat integrator run
over each segment's joined grid, the grid points of the stamps."""

import numpy as np
import pytest

from seat_occupant_sim import contract
from seat_occupant_sim.offline.seat_grid import BLOCK_STEPS, MAX_BATCH_SUBSTEPS, SeatGrid
from seat_occupant_sim.seat_motion import SampleStream, SeatFrame, SeatIntegrator
from seat_occupant_sim.seat_motion.seat_position import SeatPosition

T0 = 1_700_000_000_000_000_000
DT = 1e-4
STALE_S = 0.5


def drive(seed=0):
    """Vertical seat samples at 1 kHz, jittered, with a 0.8 s gap (held, then at rest) and a
    12 s gap (the model restarts), as (stamps, values)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 30.0, 1e-3)
    t = t[~((t > 4.0) & (t < 4.8)) & ~((t > 10.0) & (t < 22.0))]
    t = t + rng.uniform(-3e-4, 3e-4, t.size)
    values = np.sin(2 * np.pi * 3.0 * t) + 0.2 * rng.normal(size=t.size)
    return T0 + np.rint(t * 1e9).astype(np.int64), values


def pieces_of(stamps, values, chunk, motion=True, substeps=True):
    grid = SeatGrid(DT, frame=SeatFrame(max_gap_s=STALE_S),
                    position=SeatPosition(max_gap_s=STALE_S), stale_after_s=STALE_S,
                    stale_policy='zero', max_abs_accel_m_s2=contract.MAX_ABS_ACCEL_M_S2,
                    gap_reset_s=10.0, corner_hz=0.1, reset=True, substeps=substeps,
                    motion=motion, problems=[])
    chunks = [(stamps[i:i + chunk], values[i:i + chunk]) for i in range(0, stamps.size, chunk)]
    return list(grid.pieces(chunks)), grid.problems


def segments_of(pieces):
    """Per segment: origin, the runs' samples (t, grid) and the blocks, in order."""
    segments = []
    for kind, *piece in pieces:
        if kind == 'segment':
            segments.append({'origin': piece[0], 't': [], 'grid': [], 'rows': [],
                             'blocks': [], 'runs': 0})
        elif kind == 'run':
            t_ns, _, grid, rows, *_ = piece
            segment = segments[-1]
            segment['t'].append(t_ns)
            segment['grid'].append(grid)
            segment['rows'].append(rows)
            segment['runs'] += 1
        else:
            segments[-1]['blocks'].append(piece)
    return segments


@pytest.mark.parametrize('chunk', [700, 16_384])
def test_the_blocks_are_the_stream_rule_and_one_integrator_run_over_each_segment(chunk):
    stamps, values = drive()
    pieces, problems = pieces_of(stamps, values, chunk)
    assert [p for p in problems if 'restarted' in p]          # the 12 s gap restarts
    segments = segments_of(pieces)
    assert [s['origin'] for s in segments] == [int(stamps[0]),
                                                int(stamps[np.argmax(np.diff(stamps)) + 1])]
    answered = np.concatenate([np.concatenate(s['rows']) for s in segments])
    np.testing.assert_array_equal(answered, np.arange(stamps.size))   # every sample, once
    for segment in segments:
        t_ns = np.concatenate(segment['t'])
        grid = np.concatenate(segment['grid'])
        np.testing.assert_array_equal(
            grid, np.rint((t_ns - segment['origin']) * 1e-9 / DT).astype(np.int64))
        blocks = segment['blocks']
        assert all(len(b[1]) <= 2 * BLOCK_STEPS + 1 for b in blocks)
        # the half steps of the blocks, joined (each block starts where the last ended)
        assert all(a[0][-1] == b[0][0] for a, b in zip(blocks, blocks[1:]))
        seat = np.concatenate([blocks[0][0][:1]] + [b[0][1:] for b in blocks])
        assert seat.size == 2 * grid[-1] + 1
        whole = SampleStream(stamps.size, STALE_S, 'zero', origin_ns=segment['origin'])
        whole.extend(t_ns, values[np.concatenate(segment['rows'])])
        rule = whole.values_at(0.5 * np.arange(seat.size) * DT)
        np.testing.assert_allclose(seat, rule, rtol=0, atol=1e-12)
        if segment is segments[0]:                    # the 0.8 s gap: held, then at rest
            assert np.any(rule == 0.0) and np.ptp(rule) > 1.0
        # velocity and displacement at the samples: one integrator over the joined grid
        integrator = SeatIntegrator(DT, 0.1)
        v, d = integrator.update(seat, at=2 * grid)
        stepped = grid > 0                     # samples at grid point 0 take the rest state
        got_v = np.concatenate([b[2][0] for b in blocks])
        got_d = np.concatenate([b[2][1] for b in blocks])
        np.testing.assert_allclose(got_v, v[stepped], rtol=0, atol=1e-12)
        np.testing.assert_allclose(got_d, d[stepped], rtol=0, atol=1e-12)
        assert (blocks[-1][2][2], blocks[-1][2][3]) == pytest.approx(
            (integrator.velocity, integrator.displacement), abs=1e-12)


def test_batches_of_substeps_stay_bounded_and_without_substeps_nothing_else_is_made():
    stamps, values = drive(seed=1)
    pieces, _ = pieces_of(stamps[::10], values[::10], 16_384)     # 100 Hz: 100 steps a sample
    k, runs = 0, 0
    for kind, *piece in pieces:
        if kind == 'segment':
            k = 0
        elif kind == 'run':
            runs += 1
            assert int(piece[2][-1]) - k <= MAX_BATCH_SUBSTEPS
            k = max(k, int(piece[2][-1]))
    assert runs >= 3
    lean, _ = pieces_of(stamps, values, 16_384, motion=False, substeps=False)
    blocks = [p for p in lean if p[0] == 'block']
    assert blocks and all(b[2] is None and b[3] is None for b in blocks)
