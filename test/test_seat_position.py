"""The seat away from the sensor: rigid-body motion f(r) = f(0) + α × r + ω × (ω × r), from an
Imu (ω, α its derivative) and from an AccelStamped (α), against a vehicle in closed form
(helpers/rigid_drive.py), logged by rosbags' writer; the seat at the sensor changes nothing."""

import json
import math
import subprocess

import numpy as np
import pytest

from helpers.cli import child_argv
from helpers.rigid_drive import (DURATION_S, GRAVITY, SEAT_R, motion, seat_force, T0_NS,
                                 weighted_rms, write_drive)
from seat_occupant_sim.model import load_config_file
from seat_occupant_sim.offline import rate_samples, ReplayOptions, run_replay
from seat_occupant_sim.seat_motion.seat_position import SeatPosition, seat_position_problem
from test_bag_fixtures import REPO

MODEL = load_config_file(REPO / 'config' / 'occupant.yaml')
REFERENCE_FS = 2000.0


@pytest.fixture(scope='module')
def drives(tmp_path_factory):
    """The drive at 100 Hz as an Imu log and as an AccelStamped log."""
    root = tmp_path_factory.mktemp('rigid')
    return {kind: write_drive(root / kind, kind) for kind in ('imu', 'accel')}


def reference_seat_a_w(r) -> float:
    """Wk a_w of the seat's vertical (sensor z, gravity removed) over the logged record,
    the weighting simulated from rest by scipy on the analytic signal."""
    t = np.arange(round((DURATION_S - 0.01) * REFERENCE_FS) + 1) / REFERENCE_FS
    return weighted_rms('Wk', seat_force(t, np.asarray(r))[:, 2] - GRAVITY, REFERENCE_FS)


@pytest.mark.parametrize('kind', ['imu', 'accel'])
def test_seat_ahead_and_aside_rides_the_analytic_vertical_within_1_percent(drives, kind):
    summary = run_replay(drives[kind], *MODEL, axis='z',
                         options=ReplayOptions(seat_position_m=tuple(SEAT_R)))
    assert summary.problems == []
    seat = summary.comfort.locations['seat'].figures['Wk']
    expected = reference_seat_a_w(SEAT_R)
    at_sensor = reference_seat_a_w((0.0, 0.0, 0.0))
    assert expected > 3 * at_sensor             # the lever arm is most of the seat's ride
    # measured: -0.16 % (Imu: 3-point derivative of ω at 100 Hz), AccelStamped alike; the
    # reference and the product both start the weighting at rest
    assert seat.a_w == pytest.approx(expected, rel=0.01)
    assert summary.seat_input['seat_position_m'] == pytest.approx(SEAT_R.tolist())
    assert 'seat at (+1.500, +0.400, +0.300) m' in summary.seat_input['seat_position']


@pytest.mark.parametrize('kind', ['imu', 'accel'])
def test_seat_at_the_sensor_gives_the_figures_of_the_readings_alone_bit_for_bit(drives, kind):
    """[0, 0, 0] skips the transform: the linear readings rated as before this feature (the
    driver's three-column path, which has no angular motion) give identical figures."""
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.seat_motion import SeatFrame
    summary = run_replay(drives[kind], *MODEL, axis='z')
    linear_only, _, problems = rate_samples(
        [(b.t_ns, b.xyz) for b in read_seat_motion(drives[kind]).blocks()], *MODEL,
        frame=SeatFrame('z'))
    assert problems == []
    for location in ('seat', 'head', 'torso', 'seat_x', 'seat_y'):
        replayed = summary.comfort.locations[location].figures
        (weighting, figures), = replayed.items()
        assert figures.a_w == linear_only[location].a_w, location
        assert figures.vdv == linear_only[location].vdv, location
        assert figures.mtvv == linear_only[location].mtvv, location


def test_derivative_of_the_angular_velocity_is_the_same_in_any_blocks_and_accurate():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.009, 0.011, 600))             # 100 Hz with jitter
    stamps = T0_NS + np.rint(t * 1e9).astype(np.int64)
    omega = motion(t)['omega']
    alpha = motion(t)['alpha']
    linear = rng.normal(size=(600, 3))

    def run(cuts):
        position = SeatPosition(SEAT_R)
        parts = [position.push(stamps[a:b], linear[a:b], omega[a:b], np.arange(a, b))
                 for a, b in zip(cuts, cuts[1:])] + [position.finish()]
        return [np.concatenate([getattr(p[i], name) for p in parts])
                for i, name in ((0, 't_ns'), (0, 'linear'), (0, 'rows'), (1, 'alpha'))]

    whole = run([0, 600])
    for cuts in ([0, 1, 2, 3, 300, 600], list(range(601))):
        for a, b in zip(whole, run(cuts)):
            np.testing.assert_array_equal(a, b)
    t_ns, moved, rows, estimate = whole
    np.testing.assert_array_equal(t_ns, stamps)
    np.testing.assert_array_equal(rows, np.arange(600))
    # interior: the parabola's slope, error ~ (2πf h)²/6 = 0.11 % of the pitch acceleration at
    # 1.3 Hz and 10 ms; measured 0.13 % of the peak with this jitter; bound 0.2 %
    peak = np.abs(alpha).max()
    assert np.abs(estimate - alpha)[1:-1].max() < 2e-3 * peak
    np.testing.assert_allclose(moved, linear + np.cross(estimate, SEAT_R)
                               + np.cross(omega, np.cross(omega, SEAT_R)), rtol=1e-12)


def test_no_derivative_across_a_gap_and_none_for_a_lone_sample():
    t_ns = np.array([0, 10, 20, 1000, 5000], dtype=np.int64) * 1_000_000   # gaps > 0.5 s
    omega = np.array([[0, 0, 0.0], [0, 0.1, 0], [0, 0.2, 0], [0, 9.0, 0], [0, -9.0, 0]])
    position = SeatPosition((1.0, 0.0, 0.0))
    first = position.push(t_ns, np.zeros((5, 3)), omega, np.arange(5))
    last = position.finish()
    alpha = np.concatenate((first[1].alpha, last[1].alpha))[:, 1]
    np.testing.assert_allclose(alpha, [10.0, 10.0, 10.0, 0.0, 0.0])   # one-sided at the ends


def test_seat_at_the_sensor_passes_the_readings_through_untouched():
    position = SeatPosition()
    linear = np.array([[0.1, 0.2, 9.8], [0.3, 0.1, 9.7]])
    seat, turn = position.push(np.array([1, 2]), linear, np.ones((2, 3)), np.arange(2))
    assert np.shares_memory(seat.linear, linear) and position.describe().startswith('seat at the sensor')
    assert turn.t_ns.tolist() == [1]                      # α waits for the next sample


@pytest.mark.parametrize('value, words', [((1.0, 2.0), 'three numbers'),
                                           ((0.0, math.nan, 0.0), 'finite'),
                                           ((30.0, 0.0, 0.0), 'more than 10 m'),
                                           ('abc', 'three numbers')])
def test_a_seat_position_that_is_none_is_refused_with_the_reason(value, words):
    assert words in seat_position_problem(value)
    with pytest.raises(ValueError, match=words):
        SeatPosition(value)


def test_cli_states_the_seat_position_and_refuses_a_bad_one(drives):
    done = subprocess.run(child_argv('replay', str(drives['accel']), '--axis', 'z',
                                     '--seat-position', '1.5,0.4,0.3', '--json'), cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary['seat_input']['seat_position_m'] == [1.5, 0.4, 0.3]
    assert 'centripetal term' in summary['seat_input']['seat_position']   # Accel: no ω
    assert summary['comfort']['locations']['seat_ry']['We']['a_w'] > 0
    bad = subprocess.run(child_argv('replay', str(drives['accel']), '--seat-position',
                                    '15,0,0'), cwd=REPO, capture_output=True, text=True,
                         timeout=300)
    assert bad.returncode == 2 and 'more than 10 m' in bad.stderr, bad.stderr


@pytest.mark.parametrize('kind', ['imu', 'accel'])
def test_auto_vertical_is_found_in_the_sensors_own_reading_with_the_seat_away(drives, kind):
    """The seat 1.5 m ahead swings through more than the 3° a steady window allows, the sensor
    at the centre does not: gravity is looked for in the sensor's reading."""
    summary = run_replay(drives[kind], *MODEL,
                         options=ReplayOptions(seat_position_m=tuple(SEAT_R)))
    assert summary.problems == []
    found_s = summary.seat_input['vertical_found_after_s']
    assert found_s is not None and found_s < 3.0
    tilt = float(summary.seat_input['vertical'].split(' deg from sensor z')[0].rsplit(' ', 1)[1])
    assert tilt < 0.5            # the drive pitches 1.7° and rolls 1.5° about level
    t = found_s + np.arange(round((DURATION_S - 0.01 - found_s) * REFERENCE_FS) + 1) / REFERENCE_FS
    expected = weighted_rms('Wk', seat_force(t, np.asarray(SEAT_R))[:, 2] - GRAVITY, REFERENCE_FS)
    # as the explicit axis above (-0.16 %), over the stretch rated after the search
    assert summary.comfort.locations['seat'].figures['Wk'].a_w == pytest.approx(expected, rel=0.01)


def test_fleet_and_report_rate_the_seat_where_it_is(drives, tmp_path, capsys):
    """--seat-position reaches every driver of the offline engine: the fleet's row and the
    report's comfort table hold the replay's seat figures with it (not the sensor's)."""
    import pyarrow.parquet as pq
    from seat_occupant_sim.cli import main as cli
    from seat_occupant_sim.fleet.table import comfort_column
    from test_report import COMFORT_ROW
    where = ['--axis', 'z', '--seat-position', ','.join(str(v) for v in SEAT_R)]
    seat = run_replay(drives['imu'], *MODEL, axis='z',
                      options=ReplayOptions(seat_position_m=tuple(SEAT_R))).comfort
    sensor = run_replay(drives['imu'], *MODEL, axis='z').comfort
    a_w = seat.locations['seat'].figures['Wk'].a_w
    assert a_w > 2 * sensor.locations['seat'].figures['Wk'].a_w
    table = tmp_path / 'fleet.parquet'
    assert cli(['fleet', str(drives['imu'].parent), '--out', str(table), '--workers', '1',
                '--no-progress', *where]) == 0
    row, = pq.read_table(table).to_pylist()
    assert row['status'] == 'ok' and row[comfort_column('seat', 'Wk', 'a_w')] == a_w
    page = tmp_path / 'report.html'
    assert cli(['report', str(drives['imu']), '--html', str(page), *where]) == 0
    capsys.readouterr()
    printed = {(r[0], r[1]): float(r[2]) for r in COMFORT_ROW.findall(page.read_text())}
    assert printed[('seat', 'Wk')] == pytest.approx(a_w, abs=5e-4)      # three decimals
    assert printed[('seat_ry', 'We')] == pytest.approx(
        seat.locations['seat_ry'].figures['We'].a_w, abs=5e-4)
