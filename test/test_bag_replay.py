"""Offline replay of foreign logs: the OUT file, its agreement with the driver, determinism,
the command line and bad logs."""

import hashlib
import json
import shlex
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from seat_occupant_sim.offline.replay import ReplayOptions, run_replay
from seat_occupant_sim.bag.seat_log import SeatMotionError
from seat_occupant_sim.cli import main as cli
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, Simulator, load_preset
from seat_occupant_sim.offline.driver import simulate_samples
from test_bag_fixtures import (drive_reference, GRAVITY, PEAK_RTOL, SEAT_AW_RTOL, T0_NS,
                               accel_stamped, imu, imu_log, seat_signal, write_foreign)

PARAMS = load_preset('muksian_nash_1974')
INTEGRATION = IntegrationParams()
@pytest.fixture(scope='module')
def reference():
    """(peak ARs over the drive, over its last 2 s, the seat's a_w), computed independently
    (test_bag_fixtures.drive_reference)."""
    return drive_reference(PARAMS.heart_rate_bpm / 60)


@pytest.fixture(scope='module')
def log(tmp_path_factory):
    return imu_log(tmp_path_factory.mktemp('foreign') / 'drive', count=3000)


@pytest.fixture(scope='module')
def long_log(tmp_path_factory):
    """20 s at 1 kHz: several of the replay's batches."""
    return imu_log(tmp_path_factory.mktemp('long') / 'drive', count=20_000)


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_out_holds_the_input_copy_and_every_occupant_topic_in_log_time(log, tmp_path,
                                                                       reference):
    before = _digest(log)
    out = tmp_path / 'out.mcap'
    summary = run_replay(log, PARAMS, INTEGRATION, axis='z', options=ReplayOptions(out=out))
    assert _digest(log) == before                               # input untouched
    assert summary.samples == 3000 and summary.problems == []
    with AnyReader([out]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        rows = [(c.topic, t, raw) for c, t, raw in reader.messages()]
        decoded = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in
                   reader.messages()]
    states = [m for topic, m in decoded if topic == '/occupant/state']
    ratios = [m for topic, m in decoded if topic == '/occupant/acceleration_ratios']
    comfort = [m for topic, m in decoded if topic == '/occupant/ride_comfort']
    assert counts == {'/seat/imu': 3000, '/occupant/state': 3000,
                      '/occupant/acceleration_ratios': 30, '/occupant/ride_comfort': 27,
                      '/occupant/health_exposure': 3, '/occupant/markers': 89}
    log_times = [t for _, t, _ in rows]
    assert log_times == sorted(log_times)                       # file order = log-time order
    with open(log, 'rb') as stream:
        originals = [(m.log_time, m.data) for _, _, m in make_reader(stream).iter_messages()]
    copied = [(t, raw) for topic, t, raw in rows if topic == '/seat/imu']
    assert copied == originals                                  # byte for byte, same log time
    state_times = [t for topic, t, _ in rows if topic == '/occupant/state']
    assert state_times == [t for t, _ in originals]
    assert np.allclose([s.seat_acceleration for s in states], seat_signal(np.arange(3000)),
                       atol=1e-9)
    last = ratios[-1]
    assert (last.definition, last.window_s, last.sample_count) == (
        'sliding_window_abs_accel', 2.0, 2000)                  # 2 s of 1 kHz samples
    assert last.seat_peak == pytest.approx(2.0, abs=1e-3)
    np.testing.assert_allclose(last.peak, reference[1], rtol=PEAK_RTOL)
    assert [m.location for m in comfort[-9:]] == ['seat', 'head', 'torso', 'seat_x', 'seat_y',
                                                  'seat_rx', 'seat_ry', 'seat_rz', 'seat_total']
    assert comfort[-9].duration_s == pytest.approx(3.0, abs=0.01) and comfort[-9].a_w > 0


def test_state_values_are_what_the_offline_driver_computes(log, tmp_path):
    out = tmp_path / 'out.mcap'
    run_replay(log, PARAMS, INTEGRATION, axis='z', options=ReplayOptions(out=out))
    sim = Simulator(PARAMS, INTEGRATION)
    sim.set_seat_frequency(None)
    stamps = T0_NS + np.arange(3000, dtype=np.int64) * 1_000_000
    logged = (seat_signal(np.arange(3000)) + GRAVITY) - GRAVITY    # as stored, as read
    responses = list(simulate_samples(sim, [(stamps, logged)]))
    expected = np.concatenate([r.acceleration for r in responses])
    with open(out, 'rb') as stream:
        decoded = [m for _, c, _, m in make_reader(stream, decoder_factories=[DecoderFactory()])
                   .iter_decoded_messages(topics=['/occupant/state'])]
    assert np.array_equal(np.array([m.acceleration for m in decoded]), expected)
    assert decoded[-1].sim_time == pytest.approx(2.999)


def test_an_interrupted_replay_keeps_every_answered_batch_in_out(long_log, tmp_path):
    """Ctrl-C during a replay: OUT is finalised with every batch the model answered, those
    still waiting for OUT's thread (and their comfort figures) too, and no thread of the
    replay is left running."""
    answered = []
    before = set(threading.enumerate())

    def interrupt_at_the_second(_log_seconds):
        if len(answered) == 2:
            raise KeyboardInterrupt
    out = tmp_path / 'out.mcap'
    with pytest.raises(KeyboardInterrupt):
        run_replay(long_log, PARAMS, INTEGRATION, axis='z', options=ReplayOptions(out=out),
                   progress=interrupt_at_the_second,
                   taps=[lambda r: answered.append(int(r.state_t_ns[-1]))])
    assert [t.name for t in set(threading.enumerate()) - before if t.is_alive()] == []
    with AnyReader([out]) as reader:                   # it opens: summary and footer written
        states = [c for c in reader.connections if c.topic == '/occupant/state']
        comfort = [reader.deserialize(raw, c.msgtype).header.stamp for c, _, raw
                   in reader.messages() if c.topic == '/occupant/ride_comfort']
        last_state = max(reader.deserialize(raw, c.msgtype).header.stamp.sec * 10**9
                         + reader.deserialize(raw, c.msgtype).header.stamp.nanosec
                         for c, _, raw in reader.messages(connections=states))
    assert last_state == answered[-1] and states[0].msgcount < 20_000
    in_last_batch = [s for s in comfort if answered[0] < s.sec * 10**9 + s.nanosec]
    assert in_last_batch                          # the held batch's comfort messages too


def test_sigterm_stops_an_offline_replay_as_ctrl_c_does(tmp_path):
    """SIGTERM (timeout, systemd, docker stop) midway: the command exits 128 + 15 saying so,
    and OUT is finalised (summary, footer) with the states replayed so far."""
    rate_hz, seconds = 100.0, 7200.0           # two hours: far longer than the test waits
    t = np.arange(int(rate_hz * seconds)) / rate_hz
    csv = tmp_path / 'drive.csv'
    np.savetxt(csv, np.column_stack((t, GRAVITY + np.sin(2 * np.pi * 3.0 * t))),
               delimiter=',', header='t,az', comments='', fmt='%.6f')
    out = tmp_path / 'out.mcap'
    replay = subprocess.Popen([sys.executable, '-m', 'seat_occupant_sim.cli', 'replay',
                               str(csv), '--column', 'az', '--rate', str(rate_hz), '--out',
                               str(out), '--no-progress'],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(1200):                  # OUT exists once the replay runs (SIGTERM's
            if out.exists() or replay.poll() is not None:          # handler is in place)
                break
            time.sleep(0.05)
        assert out.exists(), replay.communicate()
        time.sleep(0.5)                                        # some batches in
        replay.send_signal(signal.SIGTERM)
        _, stderr = replay.communicate(timeout=120)
    finally:
        replay.kill()
    assert replay.returncode == 128 + signal.SIGTERM, stderr
    assert 'stopped (SIGTERM)' in stderr
    with AnyReader([out]) as reader:                   # it opens: summary and footer written
        states = [c.msgcount for c in reader.connections if c.topic == '/occupant/state']
    assert 0 < states[0] < t.size


def test_out_that_cannot_grow_is_a_clear_error_not_a_hang(long_log, tmp_path):
    """A write refused midway (a file size limit, refused as a full disk refuses): the replay
    ends with the error, raised from OUT's thread on the main one, and the command says so."""
    command = shlex.join([sys.executable, '-m', 'seat_occupant_sim.cli', 'replay', str(long_log),
                          '--out', str(tmp_path / 'out.mcap'), '--no-progress'])
    # SIGXFSZ ignored (inherited through exec): a write past the limit fails with EFBIG
    done = subprocess.run(['bash', '-c', f"trap '' XFSZ; ulimit -f 100; exec {command}"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert 'File too large' in done.stderr


def test_summary_ratios_and_comfort(log, reference):
    summary = run_replay(log, PARAMS, INTEGRATION, axis='z')
    assert summary.seat_peak == pytest.approx(2.0, abs=1e-3)
    assert set(summary.peak_ratio) == set(BODY_NAMES)
    np.testing.assert_allclose([summary.peak_ratio[b] for b in BODY_NAMES], reference[0],
                               rtol=PEAK_RTOL)
    report = summary.comfort.to_dict()
    assert set(report['locations']) == {'seat', 'head', 'torso', 'seat_x', 'seat_y', 'seat_rx',
                                        'seat_ry', 'seat_rz', 'seat_total'}
    assert report['sample_rates_hz']['seat'] == 1000.0          # from the model's substeps
    seat_aw = report['locations']['seat']['Wk']['a_w']
    assert seat_aw == pytest.approx(reference[2], rel=SEAT_AW_RTOL)
    assert summary.out is None and summary.messages_written == 0


def test_writing_out_leaves_every_figure_of_the_summary_as_it_is(log, tmp_path):
    """OUT is cut at the message cadences and written by a thread: the figures stay exact."""
    def figures(summary):
        d = summary.to_dict()
        return {k: v for k, v in d.items() if k not in ('wall_s', 'startup_s', 'out',
                                                         'messages_written', 'times_real_time',
                                                         'times_real_time_after_startup')}
    alone = run_replay(log, PARAMS, INTEGRATION)
    written = run_replay(log, PARAMS, INTEGRATION, options=ReplayOptions(out=tmp_path / 'o.mcap'))
    assert written.messages_written > 2 * written.samples
    assert figures(written) == figures(alone)


def test_same_log_and_options_give_the_same_file(log, tmp_path):
    (tmp_path / 'a').mkdir()
    (tmp_path / 'b').mkdir()
    first, second = tmp_path / 'a' / 'out.mcap', tmp_path / 'b' / 'out.mcap'   # one name: the
    # file name is part of the rosbag2 metadata
    run_replay(log, PARAMS, INTEGRATION, options=ReplayOptions(out=first))
    run_replay(log, PARAMS, INTEGRATION, options=ReplayOptions(out=second))
    assert _digest(first) == _digest(second)


def test_accel_stamped_log_without_gravity(tmp_path):
    path = write_foreign(tmp_path / 'bag', {'/ride/accel': [
        (T0_NS + k * 10**6, accel_stamped(T0_NS + k * 10**6, float(seat_signal(k))))
        for k in range(1500)]})
    out = tmp_path / 'out.mcap'
    summary = run_replay(path, PARAMS, INTEGRATION, remove_gravity=False,
                         options=ReplayOptions(out=out))
    assert summary.topic == '/ride/accel' and summary.samples == 1500
    with AnyReader([out]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections}['/ride/accel'] == \
            'geometry_msgs/msg/AccelStamped'


def test_out_never_replaces_the_log_or_an_existing_file(log, tmp_path):
    with pytest.raises(ValueError, match='refusing to write over it'):
        run_replay(log, PARAMS, INTEGRATION, options=ReplayOptions(out=log, overwrite=True))
    existing = tmp_path / 'x.mcap'
    existing.write_bytes(b'keep')
    with pytest.raises(FileExistsError):
        run_replay(log, PARAMS, INTEGRATION, options=ReplayOptions(out=existing))
    assert existing.read_bytes() == b'keep'


def test_truncated_log_is_replayed_as_far_as_it_goes(tmp_path):
    path = imu_log(tmp_path / 'bag', count=12000)
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(path.read_bytes()[:int(path.stat().st_size * 0.6)])
    summary = run_replay(cut, PARAMS, INTEGRATION)
    assert 0 < summary.samples < 12000
    assert any('cut off' in p for p in summary.problems)


def test_command_line_json_summary_and_errors(log, tmp_path, capsys):
    assert cli(['replay', str(log), '--json', '--no-progress']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['samples'] == 1000 and result['topic'] == '/seat/imu'   # 2 s: the vertical
    assert result['seat_input']['left_out_samples'] == 2000
    assert result['comfort']['locations']['head']['Wk']['a_w'] > 0
    assert cli(['replay', str(log), '--topic', 'seat/nothing']) == 2
    assert 'no topic /seat/nothing; topics in the log: /seat/imu' in capsys.readouterr().err
    assert cli(['replay', str(log), '--speed', '2']) == 2
    assert '--speed applies to --live' in capsys.readouterr().err
    out = tmp_path / 'o.mcap'
    assert cli(['replay', str(log), '--out', str(out), '--no-progress']) == 0
    text = capsys.readouterr().out
    assert 'x real time' in text and f'to {out}' in text and 'Ride comfort' in text
    assert cli(['replay', str(log), '--out', str(out)]) == 1       # exists: not overwritten
    assert 'exists' in capsys.readouterr().err


def test_not_an_mcap_is_a_clear_error(tmp_path):
    path = tmp_path / 'x.mcap'
    path.write_text('hello')
    with pytest.raises(SeatMotionError, match='not an MCAP file'):
        run_replay(path, PARAMS, INTEGRATION)


def test_samples_the_driver_rejects_are_reported_and_left_out_consistently(tmp_path):
    messages = [(T0_NS + k * 10**6, imu(T0_NS + k * 10**6, GRAVITY + (500.0 if k == 700 else
                                                                      float(seat_signal(k)))))
                for k in range(1500)]
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': messages})
    out = tmp_path / 'out.mcap'
    summary = run_replay(path, PARAMS, INTEGRATION, axis='z', options=ReplayOptions(out=out))
    assert summary.samples == 1499
    assert any('|acceleration| above' in p for p in summary.problems), summary.problems
    assert any('1 input samples were not answered' in p for p in summary.problems)
    with AnyReader([out]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts['/seat/imu'] == counts['/occupant/state'] == 1499


def test_a_model_whose_step_end_accelerations_are_meaningless_is_marked(log):
    import warnings
    from seat_occupant_sim.model import model_from_options
    assert run_replay(log, PARAMS, INTEGRATION).to_dict()['unstable_step'] == []
    params, integration = model_from_options({'model.friction_model': 'signum'})
    summary = run_replay(log, params, integration)
    assert 'signum' in summary.to_dict()['unstable_step'][0]
    assert 'UNSTABLE STEP, figures meaningless: signum' in summary.format_text()
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')                       # the Simulator's FrictionWarning
        params, integration = model_from_options({'model.friction_model': 'tanh',
                                                  'integration.dt': 1e-4,
                                                  'integration.allow_unstable': True})
        summary = run_replay(log, params, integration)
    assert 'tanh is stiff' in summary.unstable_step[0]
