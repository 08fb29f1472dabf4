"""Any mounting, any input rate: a 100 Hz IMU log (rosbags' writer), tilted and upside down,
with stamp jitter, rated against an independent Wk/Wd from the analogue definition."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from seat_occupant_sim.comfort.weightings import weighting_magnitude
from seat_occupant_sim.model import load_preset, IntegrationParams
from seat_occupant_sim.offline import ReplayOptions, run_replay
from test_bag_fixtures import GRAVITY, imu, T0_NS, write_foreign

PARAMS = load_preset('muksian_nash_1974')
INTEGRATION = IntegrationParams()
VERTICAL = ((1.0, 1.0), (3.0, 1.5), (6.0, 0.8))      # (Hz, m/s^2 amplitude)
FORE_AFT, LATERAL = (1.5, 0.5), (2.5, 0.3)
DURATION_S = 30.0


def drive(t: np.ndarray) -> np.ndarray:
    """World seat acceleration (x fore-aft, y lateral, z up) with gravity, as read at rest."""
    z = sum(a * np.sin(2 * np.pi * f * t) for f, a in VERTICAL)
    return np.column_stack([FORE_AFT[1] * np.sin(2 * np.pi * FORE_AFT[0] * t),
                            LATERAL[1] * np.sin(2 * np.pi * LATERAL[0] * t), z + GRAVITY])


def analogue_a_w(tones, weighting: str) -> float:
    """RMS of a sum of tones through the analogue |W(f)|: independent of the digital filters."""
    return float(np.sqrt(sum((a * weighting_magnitude(weighting, np.array([f]))[0]) ** 2 / 2
                             for f, a in tones)))


def log(directory: Path, rate_hz: float, euler_deg, jitter: float, seed: int = 3) -> Path:
    rng = np.random.default_rng(seed)
    n = int(DURATION_S * rate_hz)
    t = (np.arange(n) + jitter * rng.uniform(-0.5, 0.5, n)) / rate_hz
    rotation = Rotation.from_euler('zyx', euler_deg, degrees=True).as_matrix()
    sensor = drive(t) @ rotation           # readings in sensor axes: R^T a for each row
    stamps = T0_NS + np.rint(t * 1e9).astype(np.int64)
    return write_foreign(directory, {'/seat/imu': [
        (int(s), imu(int(s), float(v[2]), x=float(v[0]), y=float(v[1])))
        for s, v in zip(stamps, sensor)]})


def comfort(summary, location: str, weighting: str = 'Wk') -> float:
    return summary.comfort.to_dict()['locations'][location][weighting]['a_w']


@pytest.fixture(scope='module')
def reference(tmp_path_factory):
    """The same drive, level, at 1 kHz without jitter."""
    path = log(tmp_path_factory.mktemp('ref') / 'ref', 1000.0, (0, 0, 0), 0.0)
    return run_replay(path, PARAMS, INTEGRATION, axis='z')


@pytest.mark.parametrize('euler_deg', [(0, 0, 180), (0, 12, 172), (25, -8, 15)])
def test_tilted_100_hz_imu_gives_the_seat_and_occupant_comfort(tmp_path, reference, euler_deg):
    summary = run_replay(log(tmp_path / 'bag', 100.0, euler_deg, 0.3), PARAMS, INTEGRATION)
    assert summary.problems == []
    assert summary.seat_input['stable_gravity']
    seat = comfort(summary, 'seat')
    assert seat == pytest.approx(analogue_a_w(VERTICAL, 'Wk'), rel=0.05)
    horizontal = np.hypot(comfort(summary, 'seat_x', 'Wd'), comfort(summary, 'seat_y', 'Wd'))
    expected = np.hypot(analogue_a_w([FORE_AFT], 'Wd'), analogue_a_w([LATERAL], 'Wd'))
    assert horizontal == pytest.approx(expected, rel=0.05)     # yaw mixes x and y, not the sum
    for body in ('head', 'torso'):
        assert comfort(summary, body) == pytest.approx(comfort(reference, body), rel=0.05)
    assert summary.seat_input['bandwidth_hz'] == pytest.approx(50.0, rel=0.05)
    tilt = summary.seat_input['tilt_from_sensor_z_deg']
    up = Rotation.from_euler('zyx', euler_deg, degrees=True).as_matrix().T @ [0, 0, 1]
    assert tilt == pytest.approx(np.degrees(np.arccos(up[2])), abs=1.0)   # 1 s of a moving seat


def test_auto_equals_the_explicit_axis_upside_down(tmp_path):
    path = log(tmp_path / 'bag', 100.0, (0, 0, 180), 0.3)
    auto = run_replay(path, PARAMS, INTEGRATION)
    explicit = run_replay(path, PARAMS, INTEGRATION, axis='-z')
    for location in ('seat', 'head', 'torso'):
        assert comfort(auto, location) == pytest.approx(comfort(explicit, location), rel=0.01)
    assert auto.peak_ratio['head'] == pytest.approx(explicit.peak_ratio['head'], rel=0.01)


def test_a_gravity_free_log_with_auto_says_which_option_to_pass(tmp_path):
    t = np.arange(300) / 100.0
    stamps = T0_NS + np.rint(t * 1e9).astype(np.int64)
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (int(s), imu(int(s), float(np.sin(9 * tt)), x=0.0, y=0.0)) for s, tt in zip(stamps, t)]})
    summary = run_replay(path, PARAMS, INTEGRATION, options=ReplayOptions())
    assert not summary.seat_input['stable_gravity']
    assert any('no stable gravity found' in p and '--keep-gravity' in p
               for p in summary.problems), summary.problems
    assert summary.comfort is None and np.isnan(summary.peak_ratio['head'])   # not printed
    kept = run_replay(path, PARAMS, INTEGRATION, remove_gravity=False)
    assert kept.seat_input['stable_gravity'] and kept.samples == 300
