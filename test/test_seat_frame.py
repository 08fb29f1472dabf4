"""SeatFrame, the one vertical rule: per-message and block paths agree, auto finds gravity on
any mounting (the samples before it left out, NaN in blocks, None per message), and says which
option to pass when there is none."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from seat_occupant_sim.seat_motion import SeatFrame

G = 9.80665
MS = 1_000_000


def readings(euler_deg, n=3000, seed=0):
    rng = np.random.default_rng(seed)
    world = np.column_stack([0.5 * rng.standard_normal(n), 0.3 * rng.standard_normal(n),
                             G + rng.standard_normal(n)])
    rotation = Rotation.from_euler('zyx', euler_deg, degrees=True).as_matrix()
    return np.arange(n) * MS, world, world @ rotation


def test_the_node_path_and_the_log_path_give_the_same_seat_motion():
    t, _, xyz = readings((20, 10, 165))
    block, one = SeatFrame(), SeatFrame()
    by_block = np.vstack([block.transform(t[i:i + 128], xyz[i:i + 128])
                          for i in range(0, len(t), 128)])
    by_message = per_message(one, t, xyz)
    np.testing.assert_allclose(by_block, by_message, rtol=0, atol=1e-12)
    assert np.isnan(by_block[t < 2000 * MS]).all() and not np.isnan(by_block[t >= 2000 * MS]).any()
    assert block.describe() == one.describe()
    assert block.left_out == one.left_out == 2000        # two steady windows of 1 s


def per_message(frame, t, xyz):
    """transform_one over the readings, a left-out reading (None) as a NaN row."""
    rows = [frame.transform_one(int(s), *r) for s, r in zip(t, xyz.tolist())]
    return np.array([(np.nan,) * 3 if row is None else row for row in rows])


@pytest.mark.parametrize('euler_deg, forward', [((0, 0, 180), 'x'), ((30, 25, -10), 'x'),
                                                ((0, 90, 0), 'y')])   # x points down there
def test_auto_recovers_the_vertical_of_any_mounting(euler_deg, forward):
    t, world, xyz = readings(euler_deg)
    frame = SeatFrame(forward=forward)
    seat = frame.transform(t, xyz)
    settled = t >= 2000 * MS
    np.testing.assert_allclose(seat[settled, 2], world[settled, 2] - G, atol=0.05)
    up = Rotation.from_euler('zyx', euler_deg, degrees=True).as_matrix().T @ [0, 0, 1]
    assert frame.tilt_deg == pytest.approx(np.degrees(np.arccos(up[2])), abs=0.5)


def test_auto_equals_the_explicit_axis_upside_down():
    t, _, xyz = readings((0, 0, 180))
    auto, explicit = SeatFrame().transform(t, xyz), SeatFrame('-z').transform(t, xyz)
    settled = t >= 2000 * MS
    np.testing.assert_allclose(auto[settled, 2], explicit[settled, 2], atol=0.02)


def test_gravity_free_readings_find_no_vertical_and_say_which_option_to_pass():
    t, world, _ = readings((0, 0, 0))
    frame = SeatFrame()
    assert np.isnan(frame.transform(t, world - [0, 0, G])).all()
    assert frame.failure is None and frame.unsteady == 2          # the third window is open
    message = frame.unresolved()
    assert 'no stable gravity found' in message and '--keep-gravity' in message
    assert 'not g = 9.80665' in message and '3000 samples left out' in message
    assert frame.transform_one(int(t[-1]) + MS, 0.0, 0.0, 0.0) is None
    assert frame.left_out == 3001
    kept = SeatFrame(remove_gravity=False)               # gravity-free: auto means z, said so
    np.testing.assert_allclose(kept.transform(t, world)[:, 2], world[:, 2])
    assert 'gravity-free' in kept.describe()


def test_a_log_that_starts_moving_is_not_taken_for_a_tilt():
    """20 deg of turn over the first second, then steady: the first window is not steady,
    the next two are, and give the final tilt; a log that never stops turning gives none."""
    t = np.arange(3500) * MS
    turning = np.radians(np.minimum(t * 1e-9, 1.0) * 20.0)
    xyz = G * np.column_stack([np.sin(turning), np.zeros_like(turning), np.cos(turning)])
    frame = SeatFrame()
    seat = frame.transform(t, xyz)
    assert frame.unsteady == 1 and 'turned' in frame.verdict
    assert frame.tilt_deg == pytest.approx(20.0, abs=1e-6)
    assert frame.found_after_s == pytest.approx(3.0) and frame.left_out == 3000
    assert np.isnan(seat[:3000]).all()
    np.testing.assert_allclose(seat[3000:], 0.0, atol=1e-9)
    spinning = SeatFrame()
    angle = np.radians(t * 1e-9 * 20.0)                          # 20 deg/s, for good
    assert np.isnan(spinning.transform(t, G * np.column_stack(
        [np.sin(angle), np.zeros_like(angle), np.cos(angle)]))).all()
    assert 'turned' in spinning.unresolved() and '--axis z' in spinning.unresolved()


def test_a_vertical_forward_axis_is_refused_with_the_reason():
    t, _, xyz = readings((0, 90, 0))
    frame = SeatFrame()
    assert frame.transform(t, xyz) is None
    assert 'forward axis x is (nearly) vertical' in frame.failure


def test_a_pause_inside_the_window_restarts_it_and_both_paths_agree():
    """A fragment (0.2 s while the seat lurches, tilted 30 deg) then a pause longer than
    max_gap_s: the window starts again after the pause, and the level ride that follows
    gives its own vertical. Message by message and in blocks (one spanning the pause) agree."""
    t_ride, world, xyz = readings((0, 0, 0), n=3000)
    lurch = np.radians(30.0)
    fragment = G * np.tile([np.sin(lurch), 0.0, np.cos(lurch) + 0.5], (200, 1))
    t = np.concatenate([np.arange(200) * MS, 2000 * MS + t_ride])
    xyz = np.vstack([fragment, xyz])
    by_message, by_block = SeatFrame(), SeatFrame()
    one = per_message(by_message, t, xyz)
    block = np.vstack([by_block.transform(t[i:i + 150], xyz[i:i + 150])
                       for i in range(0, len(t), 150)])
    np.testing.assert_allclose(block, one, rtol=0, atol=1e-12)
    for frame in (by_message, by_block):
        assert frame.failure is None and frame.restarts == 1
        assert frame.tilt_deg == pytest.approx(0.0, abs=0.5)
    settled = t >= 4000 * MS
    np.testing.assert_allclose(one[settled, 2], world[t_ride >= 2000 * MS, 2] - G, atol=0.05)


def test_a_window_covered_to_near_its_end_is_judged_after_a_pause():
    t, world, xyz = readings((0, 0, 180), n=2000)
    first, later = t[:900], 3000 * MS + t[:1100]     # 0.9 s of a 1 s window; resumes at 3 s
    frame = SeatFrame(max_gap_s=0.3)
    frame.transform(first, xyz[:900])
    assert frame.up is None and 'searching' in frame.describe()
    seat = frame.transform(later, xyz[900:])
    assert frame.restarts == 0 and frame.tilt_deg == pytest.approx(180.0, abs=0.5)
    assert frame.found_after_s == pytest.approx(4.0) and frame.left_out == 1900
    np.testing.assert_allclose(seat[1000:, 2], world[1900:, 2] - G, atol=0.05)


def test_levelled_axes_are_right_handed_lateral_to_the_left():
    """REP 103: x forward, y left, z up; lateral = up × fore-aft, so a reading along the
    sensor's +y (a level sensor facing forward) is +lateral, and along -x is -fore-aft."""
    frame = SeatFrame('z')
    seat = frame.transform(np.array([0, 10_000_000]), np.array([[0.0, 1.5, 9.80665],
                                                                [-0.5, 0.0, 9.80665]]))
    np.testing.assert_allclose(seat, [[0.0, 1.5, 0.0], [-0.5, 0.0, 0.0]], atol=1e-12)
