"""Live replay into a real graph (with /clock), and the occupant node on the logged drive."""

import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from helpers.cli import child_argv
from helpers.graph import SpunNode
from test_bag_fixtures import REPO, T0_NS, imu_log, occupant_msgs, ros_env, seat_signal

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])  # this test run's own domain (conftest.py)


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


class Listener(SpunNode):
    """Subscriptions in this process, spun on a thread."""

    def __init__(self) -> None:
        self.received: dict[str, list] = {}
        super().__init__('bag_live_listener')

    def listen(self, msg_type, topic: str, qos=QoSProfile(depth=5000)) -> list:
        messages = self.received.setdefault(topic, [])
        self.node.create_subscription(msg_type, topic, lambda m: messages.append(
            (time.monotonic(), m)), qos)
        return messages


@pytest.fixture
def listener():
    node = Listener()
    yield node
    node.close()


def wait_until(predicate, timeout_s: float, what: str) -> None:
    """A condition with a generous deadline (the listener spins on its own thread)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f'timed out after {timeout_s} s waiting for {what}'
        time.sleep(0.05)


def _replay(*args: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run(child_argv('replay', *args), cwd=REPO,
                          env=ros_env(DOMAIN), capture_output=True, text=True,
                          timeout=timeout_s)


def test_live_replay_publishes_every_sample_at_the_recorded_pace_with_clock(listener,
                                                                            tmp_path):
    log = imu_log(tmp_path / 'bag', count=2000)                 # 2 s at 1 kHz
    samples = listener.listen(Imu, '/seat/imu')
    clock = listener.listen(Clock, '/clock', QoSProfile(depth=1000))
    done = _replay(str(log), '--live', '--clock', '50', '--speed', '2', '--delay', '2.5')
    assert done.returncode == 0, done.stderr + done.stdout
    # the last sample sent is the last one in the log: wait until it is here
    wait_until(lambda: samples and stamp_ns(samples[-1][1]) == T0_NS + 1_999_000_000
               and len(clock) >= 45, 60, 'the last sample and the clock')
    # A reliable writer delivers everything from the moment the reader has matched it; on a
    # loaded machine that match can come after the first samples (DDS discovery), so a lost
    # head is allowed, a gap or a reordering after it is not.
    received = len(samples)
    assert received >= 1000, done.stdout
    z = np.array([m.linear_acceleration.z for _, m in samples])
    assert np.allclose(z - 9.80665, seat_signal(np.arange(2000 - received, 2000)))
    # The pace is held by LogPlayback's injected-clock tests (test_bag_playback.py): here
    # arrival times would only measure this machine's load.
    ticks = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in clock]
    assert len(ticks) >= 45                                     # of 100; a lost head as above
    assert set(np.diff(ticks)) == {20_000_000}                  # 50 Hz, none lost after it
    assert T0_NS <= ticks[0] and ticks[-1] <= T0_NS + 2 * 10**9
    assert 'published /seat/imu 2000' in done.stdout


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_the_live_replay_cleanly_waiting_or_playing(listener, tmp_path, signum):
    """Ctrl-C, or a launcher's SIGTERM, while the player waits for subscribers and while it
    plays: its summary, the problem said, the shell's status for the signal. Under rclpy's
    own handler it raised from a publish or a subscriber count with a traceback, status 1."""
    log = imu_log(tmp_path / 'bag', count=20_000)               # 20 s: still playing
    samples = listener.listen(Imu, '/seat/imu')
    # (subscribers it waits for, when it is sent the signal): two never come, so it waits
    for subscribers, when in (('2', lambda: listener.node.count_publishers('/seat/imu') > 0),
                              ('1', lambda: len(samples) > 100)):
        samples.clear()
        player = subprocess.Popen(child_argv('replay', str(log), '--live', '--json', '--delay',
                                             '0', '--subscribers', subscribers),
                                  cwd=REPO, env=ros_env(DOMAIN), stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        try:
            wait_until(when, 60, f'the player with --subscribers {subscribers}')
            player.send_signal(signum)
            out, err = player.communicate(timeout=60)
        finally:
            player.kill()
        assert player.returncode == 128 + signum, err
        summary = json.loads(out)
        assert f'interrupted by {signal.Signals(signum).name}' in summary['problems']
        assert summary['published'].get('/seat/imu', 0) < 20_000
        if subscribers == '1':
            assert summary['published']['/seat/imu'] > 100


def test_live_replay_waits_for_the_subscriptions_it_is_told_of(listener, tmp_path):
    """--subscribers N: a topic heard by two (a node and its recorder) plays once both matched
    it, so neither misses the start (the first match alone once cut a node's start off); a
    count never reached is said, and the log still plays."""
    log = imu_log(tmp_path / 'bag', count=200)
    other = Listener()                   # a second participant, as a node's recorder is
    try:
        first = listener.listen(Imu, '/seat/imu')
        second = other.listen(Imu, '/seat/imu')
        done = _replay(str(log), '--live', '--max', '--subscribers', '2')
        assert done.returncode == 0, done.stderr + done.stdout
        assert 'too few subscribers' not in done.stderr, done.stderr
        wait_until(lambda: len(first) == len(second) == 200, 30, 'every sample at both')
        assert [stamp_ns(m) for _, m in first] == [stamp_ns(m) for _, m in second]
        assert stamp_ns(first[0][1]) == T0_NS                  # from the first sample
    finally:
        other.close()
    done = _replay(str(log), '--live', '--max', '--subscribers', '3')     # one listens now
    assert done.returncode == 0, done.stderr + done.stdout
    assert 'too few subscribers to /seat/imu (1 of 3) after 10 s; playing anyway' in done.stderr
    assert 'published /seat/imu 200' in done.stdout
    refused = _replay(str(log), '--live', '--subscribers', '0')
    assert refused.returncode == 2 and 'at least 1' in refused.stderr, refused.stderr


def test_live_replay_of_a_log_without_seat_motion_says_so(tmp_path):
    log = imu_log(tmp_path / 'bag', count=10, topic='/other/imu')
    done = _replay(str(log), '--live', '--topic', '/seat/imu')
    assert done.returncode == 2
    assert 'no topic /seat/imu; topics in the log: /other/imu' in done.stderr


def test_occupant_node_with_sim_time_steps_on_the_logged_drive(listener, tmp_path,
                                                               monkeypatch):
    OccupantState = occupant_msgs().OccupantState
    from helpers.node_process import NodeProcess
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    log = imu_log(tmp_path / 'bag', count=6000)                 # 6 s of 5 Hz, 2 m/s^2
    states = listener.listen(OccupantState, '/occupant/state')
    with NodeProcess(tmp_path, excitation__source='topic', input__topic='/seat/imu',
                     use_sim_time=True, publish_rate_hz=100.0) as node:
        wait_until(lambda: listener.node.count_subscribers('/seat/imu')
                   and listener.node.count_publishers('/occupant/state'), 60,
                   'the node up and subscribed')
        assert node.alive(), node.output()
        done = _replay(str(log), '--live', '--clock', '200')
        # the node steps input.delay_s behind the log's last clock
        wait_until(lambda: states and stamp_ns(states[-1][1]) >= T0_NS + 5_900_000_000, 60,
                   'states up to the end of the log')
        output = node.output()
    assert done.returncode == 0, done.stderr + done.stdout
    stamps = np.array([stamp_ns(m) for _, m in states])
    seat = np.array([m.seat_acceleration for _, m in states])
    on_log = (stamps >= T0_NS) & (stamps <= T0_NS + 6 * 10**9)
    # 100 Hz in the node's own stamps (a stalled executor shows as a few long steps); the
    # ticks follow /clock at 200 Hz and a tick steps whole substeps (13 us)
    assert np.median(np.diff(stamps[on_log])) == pytest.approx(1e7, rel=0.01), output[-3000:]
    assert np.all(np.diff(stamps[on_log]) > 0)
    assert seat[on_log].max() > 1.5 and seat[on_log].min() < -1.5    # the logged 2 m/s^2 sine
    assert np.abs(seat[on_log]).max() < 2.1
