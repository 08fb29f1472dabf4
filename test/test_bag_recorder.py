"""The recorder process against real rclpy + Fast DDS: 1 kHz round trip, signals, kill -9,
a full disk. Publishers live in this process; the recorder is its own process, as in use."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import QoSProfile
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Imu

from seat_occupant_sim.bag.seat_log import read_seat_motion
from seat_occupant_sim.ros.recorder import recorder_command
from helpers.graph import SpunNode
from test_bag_fixtures import occupant_msgs, REPO, ros_env

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])  # this test run's own domain (conftest.py)
OccupantState = occupant_msgs().OccupantState
STATE_TYPE = 'seat_occupant_msgs/msg/OccupantState'


# Reliable writers resend what a reader missed only while their history holds it: deeper
# than any burst a test publishes, a recorder that a loaded machine holds up still gets every
# message (a depth of 10 at 1 kHz lost 125 of 2000). A history that deep also reaches a
# recorder matched later (Fast DDS gave a new volatile reader 1085 old messages): each
# recorder gets writers of its own.
HISTORY_DEPTH = 5000


class Graph(SpunNode):
    """This process's side: publishers of the two recorded topics, a /diagnostics listener."""

    def __init__(self) -> None:
        self.statuses = []
        super().__init__('bag_test_graph')
        self.imu_pub = self.state_pub = None
        self.new_writers()
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diagnostics,
                                      QoSProfile(depth=100))

    def new_writers(self) -> None:
        """Publishers of the two topics with an empty history."""
        for publisher in (self.imu_pub, self.state_pub):
            if publisher is not None:
                self.node.destroy_publisher(publisher)
        self.imu_pub = self.node.create_publisher(Imu, 'seat/imu', HISTORY_DEPTH)
        self.state_pub = self.node.create_publisher(OccupantState, 'occupant/state',
                                                    HISTORY_DEPTH)

    def _diagnostics(self, array) -> None:
        self.statuses += [s for s in array.status if s.name == '/occupant_recorder']

    def readers(self) -> set:
        """Endpoints reading our two topics (a killed recorder's stay for a while)."""
        return {tuple(info.endpoint_gid) for topic in ('/seat/imu', '/occupant/state')
                for info in self.node.get_subscriptions_info_by_topic(topic)}

    def _matched_every_reader(self, topics: tuple[str, ...]) -> bool:
        """Each of our writers of ``topics`` has matched (DDS) every reader the ROS graph lists
        for its topic: the graph learns of a new reader before the writer has matched it, and
        what is published in between never reaches it."""
        return all(publisher.get_subscription_count()
                   >= max(1, len(self.node.get_subscriptions_info_by_topic(topic)))
                   for publisher, topic in ((self.imu_pub, '/seat/imu'),
                                            (self.state_pub, '/occupant/state'))
                   if topic in topics)

    def wait_recording(self, process=None, timeout_s: float = 60.0,
                       stale: frozenset = frozenset(),
                       topics: tuple[str, ...] = ('/seat/imu', '/occupant/state')) -> None:
        """Until the recorder's own status says it subscribed to every topic (a subscription
        count alone may include others' subscribers) and our writers see a reader (one not
        in ``stale``)."""
        self.statuses.clear()
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if any({kv.key: kv.value for kv in s.values}.get('waiting_for') == ''
                   for s in self.statuses) and self._matched_every_reader(topics) and \
                    len(self.readers() - stale) >= (2 if stale else 1):
                return
            if process is not None and process.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError('the recorder never reported recording every topic')

    def wait_received(self, count: int, timeout_s: float = 60.0) -> None:
        """Until the recorder's status says it received ``count`` messages."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if any(int({kv.key: kv.value for kv in s.values}.get('received', 0)) >= count
                   for s in self.statuses):
                return
            time.sleep(0.05)
        raise AssertionError(f'the recorder did not report {count} messages received')

    def publish_until_heard(self, timeout_s: float = 60.0) -> None:
        """Message 0 on both topics every 50 ms until the recorder says it received one on
        each (our writers have matched its readers)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.publish(1)
            time.sleep(0.05)
            for status in self.statuses[-50:]:
                values = {kv.key: kv.value for kv in status.values}
                if all(not values.get(line, 'received 0,').startswith('received 0,')
                       for line in ('topic /seat/imu', 'topic /occupant/state')):
                    self.statuses.clear()
                    return
        raise AssertionError('the recorder never heard both topics')

    def wait_each_topic_received(self, count: int, timeout_s: float = 60.0,
                                 at_least: bool = False) -> None:
        """Until the recorder's status says it received ``count`` messages on each of our two
        topics (AssertionError after the timeout)."""
        lines = {'topic /seat/imu', 'topic /occupant/state'}
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for status in self.statuses[-50:]:   # another test's recorder may still report
                values = {kv.key: kv.value for kv in status.values}
                counts = [values.get(line, 'received 0,').split(',')[0].split()[-1]
                          for line in lines]
                if all(int(c) >= count if at_least else int(c) == count for c in counts):
                    return
            time.sleep(0.05)
        raise AssertionError(f'the recorder did not report {count} messages on each topic: '
                             + str([{kv.key: kv.value for kv in s.values} for s in self.statuses[-1:]]))

    def publish(self, count: int, rate_hz: float = 1000.0) -> None:
        """count messages on each topic, paced at rate_hz; message k carries k."""
        imu, state = Imu(), OccupantState()
        start = time.monotonic()
        for k in range(count):
            imu.header.stamp.sec, imu.header.stamp.nanosec = divmod(10**18 + k * 10**6, 10**9)
            imu.linear_acceleration.z = float(k)
            self.imu_pub.publish(imu)
            state.sim_time = float(k)
            self.state_pub.publish(state)
            delay = start + (k + 1) / rate_hz - time.monotonic()
            if delay > 0:
                time.sleep(delay)


@pytest.fixture
def graph():
    g = Graph()
    yield g
    g.close()


def _recorder(path, **options):
    command = recorder_command(path, ['seat/imu', ('occupant/state', STATE_TYPE), '/diagnostics'],
                               exit_with_parent=False, **options)
    return subprocess.Popen(command, cwd=REPO, env=ros_env(DOMAIN), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _stop(process, signum, timeout_s=20.0) -> str:
    process.send_signal(signum)
    try:
        return process.communicate(timeout=timeout_s)[0]
    except subprocess.TimeoutExpired:
        process.kill()
        raise AssertionError('recorder did not exit: ' + process.communicate()[0])


@pytest.mark.parametrize('signum, count', [(signal.SIGINT, 3000), (signal.SIGTERM, 500)])
def test_recorded_at_1khz_without_loss_and_decoded_by_independent_readers(graph, tmp_path,
                                                                          signum, count):
    path = tmp_path / 'rec.mcap'
    process = _recorder(path)
    try:
        graph.wait_recording(process)
        graph.publish(count)
        graph.wait_each_topic_received(count)
    finally:
        output = _stop(process, signum)
    assert process.returncode == 0, output
    with AnyReader([path]) as reader:          # needs the summary: the file was finalised
        counts = {c.topic: c.msgcount for c in reader.connections}
        z = [reader.deserialize(raw, c.msgtype).linear_acceleration.z
             for c, _, raw in reader.messages() if c.topic == '/seat/imu']
    assert counts['/seat/imu'] == counts['/occupant/state'] == count, output
    assert z == [float(k) for k in range(count)]
    with open(path, 'rb') as stream:
        decoded = list(make_reader(stream, decoder_factories=[DecoderFactory()])
                       .iter_decoded_messages())
    assert len(decoded) == sum(counts.values())
    assert 'dropped 0 (queue full 0, write errors 0)' in output
    status = graph.statuses[-1]
    values = {kv.key: kv.value for kv in status.values}
    assert values['dropped'] == '0' and int(values['written']) > 0
    assert status.level == status.OK, status.message


def test_kill_9_leaves_a_file_mcap_reads_up_to_the_last_complete_chunk(graph, tmp_path):
    path = tmp_path / 'rec.mcap'
    process = _recorder(path, chunk_size=4096)
    try:
        graph.wait_recording(process)
        graph.publish(2000)
        graph.wait_each_topic_received(2000)
        _wait_in_file(path, 2000)              # the chunk flush (1 s) put them on disk
    finally:
        process.kill()
        process.communicate(timeout=10)
    records = []
    with open(path, 'rb') as stream:           # mcap's own reader, until the cut
        try:
            for record in StreamReader(stream).records:
                records.append(record)
        except EndOfFile:
            pass
    imu_channel = next(r.id for r in records if getattr(r, 'topic', None) == '/seat/imu')
    recovered = [r for r in records if isinstance(r, Message) and r.channel_id == imu_channel]
    assert len(recovered) == 2000               # all of them were in finished chunks
    log = read_seat_motion(path)
    values = np.concatenate([xyz[:, 2] for _, xyz in log])
    assert values.tolist() == [float(k) for k in range(len(values))]
    assert len(values) == len(recovered)
    assert not log.finalised and any('not finalised' in p for p in log.problems)
    with AnyReader([path]) as reader:          # rosbags too: the file ends in a footer
        assert sum(c.topic == '/seat/imu' for c, _, _ in reader.messages()) == 2000


def _wait_in_file(path: Path, count: int, timeout_s: float = 60.0) -> None:
    """Until ``count`` seat samples of the file are on disk (read as a crash would leave it)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if sum(len(t) for t, _ in read_seat_motion(path)) >= count:
            return
        time.sleep(0.1)
    raise AssertionError(f'{count} samples never reached {path}')


def test_a_full_disk_is_reported_on_diagnostics_and_the_recorder_stays_up(graph):
    process = _recorder('/dev/full', overwrite=True)
    try:
        graph.wait_recording(process)
        graph.publish(200)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not any(s.level == s.ERROR
                                                       for s in graph.statuses):
            time.sleep(0.1)
        assert process.poll() is None          # still alive, still counting
    finally:
        output = _stop(process, signal.SIGTERM)
    errors = [s for s in graph.statuses if s.level == s.ERROR]
    assert errors and 'No space left on device' in errors[-1].message
    values = {kv.key: kv.value for kv in errors[-1].values}
    assert int(values['dropped_write_error']) > 0 and values['written'] == '0'
    assert 'No space left on device' in output and process.returncode == 1


def test_the_recorder_finalises_when_its_parent_dies(graph, tmp_path):
    path = tmp_path / "odd name's.mcap"                  # quoting survives the command line
    command = recorder_command(path, ['seat/imu'], exit_with_parent=True)
    parent = subprocess.Popen(
        [sys.executable, '-c', 'import subprocess, sys, time; '
         'p = subprocess.Popen(sys.argv[1:]); print(p.pid, flush=True); time.sleep(600)',
         *command], cwd=REPO, env=ros_env(DOMAIN), stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    try:
        graph.wait_recording(topics=('/seat/imu',))
        graph.publish(300)
        graph.wait_received(300)                        # in the file's queue, not in flight
    finally:
        parent.kill()                                   # kill -9: no chance to stop the child
        parent.wait(10)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and Path(f'/proc/{child}').exists():
        time.sleep(0.1)
    assert not Path(f'/proc/{child}').exists(), 'the recorder outlived its parent'
    with AnyReader([path]) as reader:                   # finalised: the summary is there
        assert {c.topic: c.msgcount for c in reader.connections}['/seat/imu'] == 300


def test_a_recorder_resuming_a_bag_directory_finalises_the_killed_file_and_writes_the_next(
        graph, tmp_path):
    """The node's restart, done by hand: kill -9, then a recorder with resume on the same
    directory. Every file ends up finalised (indexed readers need the summary) and the bag
    holds both runs."""
    directory = tmp_path / 'drive'
    first = _recorder(f'{directory}/', chunk_size=4096)
    try:
        graph.wait_recording(first)
        graph.publish(1000)
        graph.wait_each_topic_received(1000)
        _wait_in_file(directory / 'drive_0.mcap', 1000)
        stale = frozenset(graph.readers())
    finally:
        first.kill()
        first.communicate(timeout=10)
    graph.new_writers()                                  # without the first run's history
    second = _recorder(f'{directory}/', chunk_size=4096, resume=True)
    try:
        graph.wait_recording(second, stale=stale)
        # the graph lists the new reader before our writers have matched it: publish until
        # it has heard both topics (each message k = 0 then, read back as part of the run)
        graph.publish_until_heard()
        graph.publish(500)
        graph.wait_each_topic_received(500, at_least=True)
    finally:
        output = _stop(second, signal.SIGINT)
    assert second.returncode == 0, output
    assert sorted(p.name for p in directory.iterdir()) == [
        'drive_0.mcap', 'drive_1.mcap', 'metadata.yaml']
    for name in ('drive_0.mcap', 'drive_1.mcap'):
        with open(directory / name, 'rb') as stream:     # mcap's indexed reader
            summary = make_reader(stream).get_summary()
        assert summary is not None and summary.statistics.message_count > 0
    with AnyReader([directory]) as reader:
        z = [reader.deserialize(raw, c.msgtype).linear_acceleration.z
             for c, _, raw in reader.messages() if c.topic == '/seat/imu']
    assert z[:1000] == [float(k) for k in range(1000)]
    second_run = z[1000:]
    assert second_run[-500:] == [float(k) for k in range(500)]
    assert set(second_run[:-500]) <= {0.0}, 'before the run only the messages until heard'
