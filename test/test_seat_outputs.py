"""A seat under the pelvis through the product's outputs: logs of a floor-mounted Imu written
by rosbags (the floor a numpy band-limited noise or a pothole), replayed and rated by the
engine; the floor location against the ISO weighting written from the standard (scipy), the
SEAT value, the suspension's end stops, and the CLI's JSON."""

import json

import numpy as np
import pytest

from helpers.iso_weighting import WK, weighted
from test_bag_fixtures import GRAVITY, T0_NS, imu, write_foreign

RATE_HZ = 1000
TOPIC = '/seat/imu'


def band_noise(duration_s: float, low_hz: float, high_hz: float, rms: float,
               seed: int) -> np.ndarray:
    """numpy: a floor acceleration with a flat spectrum over low-high Hz, random phases."""
    n = round(duration_s * RATE_HZ)
    f = np.fft.rfftfreq(n, 1.0 / RATE_HZ)
    phases = np.exp(2j * np.pi * np.random.default_rng(seed).random(f.size))
    x = np.fft.irfft(np.where((f >= low_hz) & (f <= high_hz), phases, 0.0), n)
    return x * rms / np.sqrt(np.mean(x * x))


def floor_log(directory, floor: np.ndarray):
    """A rosbag2 MCAP of Imu readings (gravity on z) of the floor acceleration at RATE_HZ."""
    stamps = T0_NS + np.arange(floor.size, dtype=np.int64) * (10**9 // RATE_HZ)
    return write_foreign(directory, {TOPIC: [(int(s) + 250_000, imu(int(s), float(z) + GRAVITY))
                                             for s, z in zip(stamps, floor)]})


def replay(log, seat: str) -> dict:
    from seat_occupant_sim.model import model_from_options
    from seat_occupant_sim.offline import run_replay
    params = model_from_options({'input.mounting': 'floor', 'seat.preset': seat})
    return run_replay(log, *params, axis='z').to_dict()


@pytest.fixture(scope='module')
def random_floor(tmp_path_factory):
    """30 s of 2-20 Hz random floor, 1 m/s^2 RMS: (log, floor samples)."""
    floor = band_noise(30.0, 2.0, 20.0, 1.0, seed=5)
    return floor_log(tmp_path_factory.mktemp('random') / 'bag', floor), floor


def test_suspension_seat_isolates_a_random_floor_and_floor_rates_the_input(random_floor):
    """SEAT (ISO 10326-1) of the suspension seat below 100 % through the replay's comfort;
    the floor location is the input rated: its a_w equals the analogue Wk of ISO 2631-1
    (helpers.iso_weighting, scipy's lsim from rest) on the logged samples. Measured: 0.02 %
    apart (interpolation to the model's substeps and the 1 kHz decimation); held to 0.5 %.
    SEAT measured 28.4 % (car_cushion: 87.9 %)."""
    log, floor = random_floor
    summary = replay(log, 'suspension_seat')
    comfort = summary['comfort']
    locations = comfort['locations']
    t = np.arange(floor.size) / RATE_HZ
    reference = float(np.sqrt(np.mean(weighted(t, floor, **WK) ** 2)))
    assert locations['floor']['Wk']['a_w'] == pytest.approx(reference, rel=0.005)
    seat_value = comfort['SEAT_percent']
    assert comfort['SEAT_weighting'] == 'Wk'
    assert seat_value == pytest.approx(100.0 * locations['seat']['Wk']['a_w']
                                       / locations['floor']['Wk']['a_w'], rel=1e-12)
    assert seat_value < 100.0
    assert summary['seat']['preset'] == 'suspension_seat' and summary['seat']['suspended']
    assert summary['problems'] == []


def test_a_3g_pothole_runs_the_suspension_onto_its_end_stops(tmp_path):
    """A 3 g half-sine of 0.1 s at the floor: the replay's summary counts the frame's runs
    onto its stops and its largest travel (bounded by the buffers' stiffness), every figure
    finite. Measured: 1 contact, 49.1 mm of the +-40 mm free travel."""
    t = np.arange(5 * RATE_HZ) / RATE_HZ
    pothole = np.where((t > 2.0) & (t < 2.1), 3 * GRAVITY * np.sin(np.pi * (t - 2.0) / 0.1), 0.0)
    summary = replay(floor_log(tmp_path / 'bag', pothole), 'suspension_seat')
    seat = summary['seat']
    assert seat['end_stop_contacts'] >= 1
    assert seat['free_travel_m'] < seat['max_travel_m'] < seat['free_travel_m'] + 0.03
    assert summary['problems'] == [] and summary['unstable_step'] == []
    for figures in summary['comfort']['locations'].values():
        assert all(f['a_w'] is not None for f in figures.values())


def _json(capsys, argv) -> dict:
    from seat_occupant_sim.cli import main as cli
    assert cli(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    for timing in ('wall_s', 'startup_s', 'times_real_time', 'times_real_time_after_startup'):
        summary.pop(timing)
    return summary


def test_the_cli_rigid_floor_is_the_seat_mounting_and_a_seat_adds_its_outputs(random_floor,
                                                                              capsys):
    """`--mounting floor --seat rigid` prints the seat mounting's JSON (rigid is no seat: the
    floor is the seat surface, so there is no SEAT value to give: it is absent, not 100 %);
    `--seat car_cushion` adds the floor, the SEAT value and the seat block."""
    log, _ = random_floor
    base = ['replay', str(log), '--json', '--no-progress', '--axis', 'z']
    seat = _json(capsys, base)
    rigid = _json(capsys, base + ['--mounting', 'floor', '--seat', 'rigid'])
    assert rigid == seat
    assert 'seat' not in seat and 'SEAT_percent' not in seat['comfort']
    assert 'floor' not in seat['comfort']['locations']
    cushion = _json(capsys, base + ['--mounting', 'floor', '--seat', 'car_cushion'])
    assert cushion['seat']['preset'] == 'car_cushion' and not cushion['seat']['suspended']
    assert cushion['seat']['end_stop_contacts'] is None        # no suspension: no stops
    floor = cushion['comfort']['locations']['floor']['Wk']
    assert floor == seat['comfort']['locations']['seat']['Wk']  # the input, rated alike
    assert cushion['comfort']['SEAT_percent'] > 0.0


def test_the_report_measures_the_floor_to_seat_transmissibility(random_floor, tmp_path):
    """The report's floor-to-seat H1 (the seat surface over the floor, Welch) of the linear
    occupant on car_cushion is the linearised floor_response over 2.5-19.5 Hz (the excited
    band less the Hann window's leakage at its edges; the cushion's cubic term is idle at
    1 m/s^2). Measured: within 2.2 %, coherence above 0.996; held to 3 %, as the seat-to-head
    check of test_report.py. The page and the PNG draw both."""
    from seat_occupant_sim.cli import main as cli
    from seat_occupant_sim.model import model_from_options
    from seat_occupant_sim.model.linear import floor_response
    from seat_occupant_sim.report.drive import replay_drive
    from seat_occupant_sim.report.figures import measured_seat_transmissibility
    log, _ = random_floor
    params, integration = model_from_options({'model.preset': 'muksian_nash_1974_linear',
                                              'input.mounting': 'floor',
                                              'seat.preset': 'car_cushion'})
    from seat_occupant_sim.report.figures import COHERENCE_TRUSTED
    from seat_occupant_sim.report.png import TRANSMISSIBILITY_TITLE, report_figure
    drive = replay_drive(log, params, integration, axis='z')
    measured = measured_seat_transmissibility(drive)
    band = (measured.frequency_hz >= 2.5) & (measured.frequency_hz <= 19.5)
    good = band & (measured.coherence > 0.95)
    assert good.sum() == band.sum()
    exact = np.abs(floor_response(params, measured.frequency_hz[good])[:, 6])
    np.testing.assert_allclose(np.abs(measured.h1[good]), exact, rtol=0.03)
    axes = next(a for a in report_figure(drive, 'seat').axes
                if a.get_title().startswith(TRANSMISSIBILITY_TITLE))
    lines = {line.get_label(): line for line in axes.get_lines()}
    trusted = measured.coherence >= COHERENCE_TRUSTED
    np.testing.assert_array_equal(lines['measured H1 (seat / floor)'].get_ydata(),
                                  np.abs(measured.h1[trusted]))
    assert 'model seat car_cushion / floor, linearised' in lines
    assert 'floor-to-seat' in axes.get_title()
    page = tmp_path / 'report.html'
    assert cli(['report', str(log), '--html', str(page), '--axis', 'z', '--mounting', 'floor',
                '--seat', 'car_cushion']) == 0
    text = page.read_text()
    assert 'floor-to-seat transmissibility</h2>' in text and 'SEAT (ISO 10326-1, Wk)' in text
    assert 'measured H1 (seat \\u002f floor)' in text   # a trace name, '/' escaped by plotly
