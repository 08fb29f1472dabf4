"""occupant_node recording a rosbag2 bag directory: split files, a recorder killed and restarted,
a node killed outright. Checked with rosbags' rosbag2 reader (the directory as one bag) against
what a subscriber in this test received from the node."""

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

from seat_occupant_sim.bag.bag_directory import finalise_bag
from seat_occupant_sim.bag.queued_writer import DEFAULT_FLUSH_INTERVAL_S
from seat_occupant_sim.bag.scan import read_summary
from test_bag_fixtures import occupant_msgs

STATE = '/occupant/state'
NODE_STATUS = '/occupant_node: recorder process'
STEPPING_STATUS = '/occupant_node: stepping'
PERIOD_NS = 5_000_000                         # the shipped config's 200 Hz


@pytest.fixture
def node_process(monkeypatch):
    occupant_msgs()
    from helpers.node_process import NodeProcess
    monkeypatch.setenv('ROS_DOMAIN_ID', os.environ['ROS_DOMAIN_ID'])
    return NodeProcess


class Listener:
    """The test's subscriber: the node's state stamps and its recorder status values."""

    def __init__(self, probe) -> None:
        from seat_occupant_msgs.msg import OccupantState
        self.probe = probe
        self.states = probe.listen(OccupantState, STATE, depth=5000)
        self.arrays = probe.listen(DiagnosticArray, '/diagnostics')

    def stamps(self) -> np.ndarray:
        return np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
                         for m in self.states], np.int64)

    def status(self, name: str = NODE_STATUS):
        """The newest status of that name (None before one arrived)."""
        for array in reversed(self.arrays):
            for status in array.status:
                if status.name == name:
                    return status
        return None

    def value(self, key: str, name: str = NODE_STATUS) -> str | None:
        status = self.status(name)
        return None if status is None else {kv.key: kv.value for kv in status.values}.get(key)

    def wait(self, predicate, what: str, timeout: float = 60.0) -> None:
        self.probe.wait_for(predicate, timeout, what)


def bag_states(directory: Path) -> tuple[np.ndarray, dict]:
    """State stamps in the order rosbags' rosbag2 reader gives them, and its per-topic counts
    (from metadata.yaml); the reader opens the directory as one bag."""
    with Reader(directory) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        raw = [(c, data) for c, _, data in reader.messages() if c.topic == STATE]
    with AnyReader([directory]) as any_reader:
        stamps = [any_reader.deserialize(data, c.msgtype).header.stamp for c, data in raw]
    return np.array([s.sec * 10**9 + s.nanosec for s in stamps], np.int64), counts


def metadata(directory: Path) -> dict:
    return yaml.safe_load((directory / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']


def split_files(directory: Path) -> list[str]:
    return sorted((p.name for p in directory.glob('*.mcap')),
                  key=lambda name: int(name.rsplit('_', 1)[1].split('.')[0]))


@pytest.mark.parametrize('limit', [{'recording__max_file_duration_s': 1.0},
                                   {'recording__max_file_size_mb': 0.04}],
                         ids=['duration', 'size'])
def test_a_split_bag_holds_every_state_the_node_published_in_order(node_process, probe,
                                                                   tmp_path, limit):
    listener = Listener(probe)
    directory = tmp_path / 'drive'
    with node_process(tmp_path, recording__enabled=True, recording__path=f'{directory}/',
                      recording__chunk_size=4096, **limit) as node:
        listener.wait(lambda: len(listener.states) >= 1000, 'a thousand states (5 s)', 90)
        assert node.stop() == 0, node.output()
    output = node.log_path.read_text()
    received = listener.stamps()
    stamps, counts = bag_states(directory)
    files = split_files(directory)
    info = metadata(directory)
    assert len(files) >= 3, (files, output[-3000:])
    assert info['relative_file_paths'] == files
    assert all(read_summary(directory / name) is not None for name in files), \
        'SIGINT finalised every file, the open one too'
    assert np.all(np.diff(stamps) > 0), 'the bag holds each state once, in order'
    missing = np.setdiff1d(received, stamps)
    assert not len(missing), f'{len(missing)} states received here are not in the bag'
    assert counts[STATE] == len(stamps) >= len(received)
    assert info['message_count'] == sum(f['message_count'] for f in info['files'])
    if 'recording__max_file_duration_s' in limit:
        # rosbag2's rule: the next file starts with the first message more than the limit
        # after the open file's first, so no file spans more than the limit
        starts = [f['starting_time']['nanoseconds_since_epoch'] for f in info['files']]
        assert all(f['duration']['nanoseconds'] <= 1e9 for f in info['files'])
        assert all(b - a > 1e9 for a, b in zip(starts, starts[1:]))
    else:
        # the next file starts once the open one reached the limit on disk: each file but the
        # last began its last chunk below the limit and reached it with that chunk
        for name in files[:-1]:
            with open(directory / name, 'rb') as stream:
                last = max(make_reader(stream).get_summary().chunk_indexes,
                           key=lambda c: c.chunk_start_offset)
            end = last.chunk_start_offset + last.chunk_length + last.message_index_length
            assert last.chunk_start_offset < 40_000 <= end, (name, last)


def test_a_recorder_killed_with_9_is_restarted_and_writes_the_next_file(node_process, probe,
                                                                       tmp_path):
    listener = Listener(probe)
    directory = tmp_path / 'drive'
    with node_process(tmp_path, recording__enabled=True,
                      recording__path=f'{directory}/') as node:
        listener.wait(lambda: len(listener.states) >= 400 and listener.value('pid')
                      and listener.value('standby') == 'ready',
                      'two seconds of states, a recorder pid and its standby ready')
        os.kill(int(listener.value('pid')), signal.SIGKILL)
        # how soon is a wall-clock figure: benchmarks/bench_recorder_restart.py measures it
        listener.wait(lambda: (directory / 'drive_1.mcap').exists(), 'the next split file')
        listener.wait(lambda: listener.value('restarts') == '1'
                      and listener.status().level == listener.status().OK,
                      'the node reporting the restart')
        count = len(listener.states)
        # then long enough that a new recorder the node's writers matched late still records
        listener.wait(lambda: len(listener.states) >= count + 1000, 'five seconds more')
        warned = [s for a in listener.arrays for s in a.status
                  if s.name == NODE_STATUS and s.level == s.WARN]
        assert node.stop() == 0, node.output()
    output = node.log_path.read_text()
    assert output.count('recorder process exited with status -9') == 1, output[-3000:]
    assert 'recorder restarted (restart 1' in output
    # WARN while down and for a while after the restart, so a 1 Hz reader sees it either way
    assert warned and 'recorder exited with status -9' in warned[0].message
    down_s = float(listener.value('time_not_recording_s'))
    received = listener.stamps()
    stamps, _ = bag_states(directory)
    assert split_files(directory) == ['drive_0.mcap', 'drive_1.mcap']
    assert metadata(directory)['relative_file_paths'] == ['drive_0.mcap', 'drive_1.mcap']
    assert np.all(np.diff(stamps) > 0)
    # the gap: the states received here that the bag lacks, one run of consecutive ones
    lost = np.flatnonzero(~np.isin(received, stamps))
    assert len(lost) and np.all(np.diff(lost) == 1), 'one gap: the time without a recorder'
    gap_s = (received[lost[-1]] - received[lost[0]]) / 1e9
    # the node stepped on while nothing recorded: it published through the gap, no hole of
    # half of it. A loaded machine merges ticks and delivers well under the node's rate while
    # the new recorder starts (docs/performance.md), so the count asks a tenth
    holes_s = np.diff(received[lost]) / 1e9
    assert len(lost) >= 0.1 * gap_s * 1e9 / PERIOD_NS, (len(lost), gap_s)
    assert holes_s.max() < 0.5 * gap_s, (holes_s.max(), gap_s)
    # the gap is the time down plus what the killed recorder had not yet written (its open
    # chunk: at most the flush interval) plus the new recorder's matching after it subscribed;
    # margin 5 s for a loaded machine (a CI run took 3.5 s beyond the time down)
    assert gap_s <= down_s + DEFAULT_FLUSH_INTERVAL_S + 5.0, (gap_s, down_s)
    before, after = stamps[stamps < received[lost[0]]][-1], stamps[stamps > received[lost[-1]]][0]
    assert (after - before) / 1e9 >= gap_s, 'the bag shows it as a gap in stamps'


def test_a_node_killed_outright_leaves_a_bag_rosbags_reads_to_the_last_chunk(node_process,
                                                                            probe, tmp_path):
    listener = Listener(probe)
    directory = tmp_path / 'drive'
    with node_process(tmp_path, recording__enabled=True, recording__path=f'{directory}/',
                      recording__max_file_duration_s=1.0) as node:
        listener.wait(lambda: len(listener.states) >= 700 and listener.value('pid'),
                      'three seconds of states and a recorder pid')
        recorder = int(listener.value('pid'))
        node.process.kill()                     # the node and its recorder, both with -9
        os.kill(recorder, signal.SIGKILL)
        node.process.wait(10)
    received = listener.stamps()
    files = split_files(directory)
    info = metadata(directory)
    assert info['relative_file_paths'] == files, 'metadata.yaml lists the files there are'
    assert len(files) >= 2
    stamps, _ = bag_states(directory)           # the open file too: rosbags needs its end
    assert np.all(np.diff(stamps) > 0)
    # everything up to the last chunk that reached the disk: what the subscriber received up
    # to the bag's last state is all there
    assert not len(np.setdiff1d(received[received <= stamps[-1]], stamps))
    # and that last chunk is recent: the recorder finishes one at least every flush interval;
    # margin 3 s for a recorder that lags its input on a loaded machine
    assert (received[-1] - stamps[-1]) / 1e9 < DEFAULT_FLUSH_INTERVAL_S + 3.0
    with Reader(directory) as reader:
        read = sum(1 for _ in reader.messages())
    # metadata.yaml counted the open file up to its last flush: no more than there is
    assert info['message_count'] <= read
    assert read_summary(directory / files[-1]) is None, 'nobody finalised the open file'
    finalise_bag(directory)                     # what a resuming recorder does first
    assert all(read_summary(directory / name) is not None for name in files)
    assert np.array_equal(bag_states(directory)[0], stamps)
    assert metadata(directory)['relative_file_paths'] == files
    assert metadata(directory)['message_count'] == read


def test_a_recorder_that_cannot_start_is_retried_and_reported_warn_then_error(tmp_path, capfd):
    """The node's side alone, with a recorder command that exits at once (``/bin/false`` for
    the interpreter): each restart fails, the status goes WARN while restarts are pending and
    ERROR once they keep failing, the error is not logged at every failure, and the node goes
    on trying."""
    import rclpy
    from seat_occupant_sim.ros import diagnostics as diag
    from seat_occupant_sim.ros.recorder_supervisor import FAILING_RESTARTS, RecorderProcess
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('recording_probe', context=context)
    node.diag_status = diag.NodeStatus(node)
    node.create_publisher(DiagnosticArray, STATE, 10)   # a topic of ours the recorder records
    recorder = RecorderProcess(node, f'{tmp_path}/drive/', [(STATE, 'diagnostic_msgs/msg/DiagnosticArray')],
                               {'chunk_size': 4096, 'compression': 'zstd',
                                'python': '/bin/false'})
    try:
        levels = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            status = recorder.status()
            levels.append((status.level, status.message))
            if status.level == diag.ERROR:
                break
            time.sleep(0.02)
        values = {kv.key: kv.value for kv in status.values}
    finally:
        recorder.stop()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert status.level == diag.ERROR and 'keeps failing' in status.message, levels[-5:]
    assert any(level == diag.WARN and 'restarting' in text for level, text in levels)
    # the first start and the restarts after it failed in a row
    assert int(values['restarts']) >= FAILING_RESTARTS - 1
    assert float(values['time_not_recording_s']) > 0
    logged = capfd.readouterr().err
    assert 'recorder restarted' not in logged
    assert 1 <= logged.count('recorder process exited with status 1') < FAILING_RESTARTS


def test_a_single_file_recorder_that_exits_is_reported_and_not_restarted(tmp_path, capfd):
    """One .mcap file cannot be continued by another process: the exit is logged once and
    reported ERROR, naming the bag directory as the way to get restarts."""
    import rclpy
    from seat_occupant_sim.ros import diagnostics as diag
    from seat_occupant_sim.ros.recorder_supervisor import RecorderProcess
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('recording_probe', context=context)
    node.diag_status = diag.NodeStatus(node)
    recorder = RecorderProcess(node, str(tmp_path / 'drive.mcap'),
                               [(STATE, 'diagnostic_msgs/msg/DiagnosticArray')],
                               {'chunk_size': 4096, 'compression': 'zstd',
                                'python': '/bin/false'})
    try:
        deadline = time.monotonic() + 60
        while recorder.status().level != diag.ERROR and time.monotonic() < deadline:
            time.sleep(0.02)
        status = recorder.status()
        first_pid = recorder.process.pid
        recorder._watcher.join(30)          # it is done watching: no restart will come
        assert not recorder._watcher.is_alive() and recorder.process.pid == first_pid
    finally:
        recorder.stop()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert status.level == diag.ERROR and 'one file is not restarted' in status.message
    assert {kv.key: kv.value for kv in status.values}['restarts'] == '0'
    logged = capfd.readouterr().err
    assert logged.count('recorder process exited with status 1') == 1
    assert 'ending in "/" records a bag directory' in logged
