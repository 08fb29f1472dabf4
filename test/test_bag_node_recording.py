"""occupant_node with recording on: node -> recorder child -> MCAP -> independent readers."""

import contextlib
import os
import signal
import time

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from test_bag_fixtures import occupant_msgs

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])  # this test run's own domain (conftest.py)
RECORDED_STATES = 4000                  # four seconds of the node's 1 kHz
HELD_UP_S = 0.3                         # a recorder stopped this long (the node's writer keeps 2 s)
HOLD_UPS = 3                            # hold-ups at most, until the node publishes through one
AT_RISK = 50                            # states published during a hold-up that put it to the test


def recorder_received(arrays, topic: str) -> int:
    """What the node's recorder child last said it received on ``topic`` (0 before it did)."""
    for array in reversed(arrays):
        for status in array.status:
            if status.name == '/occupant_node_recorder':
                line = {kv.key: kv.value for kv in status.values}.get(f'topic {topic}', '')
                return int(line.split(',')[0].split()[-1]) if line else 0
    return 0


def recorder_pid(arrays) -> int | None:
    """The recorder child's pid as the node last reported it."""
    for array in reversed(arrays):
        for status in array.status:
            if status.name.endswith(': recorder process'):
                pid = {kv.key: kv.value for kv in status.values}.get('pid', '')
                return int(pid) if pid.isdigit() else None
    return None


def stamp_ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


@contextlib.contextmanager
def recording_node(probe, tmp_path, monkeypatch):
    """occupant_node at 1 kHz recording to one MCAP file, this test listening to its states
    and /diagnostics: (node, path, states heard, diagnostics heard)."""
    from helpers.node_process import NodeProcess
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    path = tmp_path / 'drive.mcap'
    received = probe.listen(occupant_msgs().OccupantState, '/occupant/state', depth=5000)
    arrays = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, publish_rate_hz=1000.0, recording__enabled=True,
                     recording__path=str(path)) as node:
        yield node, path, received, arrays


def test_node_recording_at_1khz_decodes_in_rosbags_and_mcap_with_nothing_dropped(probe,
                                                                                 tmp_path,
                                                                                 monkeypatch):
    """Recorded until the recorder's own count says it took four seconds of states (not a
    wall-clock window): every state this test received up to the bag's last is in the bag."""
    with recording_node(probe, tmp_path, monkeypatch) as (node, path, received, arrays):
        probe.wait_for(lambda: recorder_received(arrays, '/occupant/state') >= RECORDED_STATES
                       or not node.alive(), 120, f'the recorder taking {RECORDED_STATES} states')
        assert node.alive(), node.output()
        status = node.stop()
    output = node.log_path.read_text()
    assert status == 0, output
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        stamps = [reader.deserialize(raw, c.msgtype).header.stamp for c, _, raw in
                  reader.messages() if c.topic == '/occupant/state']
    assert counts['/occupant/state'] >= RECORDED_STATES, (counts, output[-2000:])
    ns = np.array([stamp_ns(s) for s in stamps])
    assert np.all(np.diff(ns) > 0)
    # four seconds of the node's own stamps, and its 10 Hz and 1 Hz outputs in them
    assert (ns[-1] - ns[0]) / 1e9 >= 0.999 * (RECORDED_STATES - 1) / 1000.0
    assert counts['/occupant/acceleration_ratios'] > 20
    assert counts['/occupant/ride_comfort'] >= 3 and counts['/diagnostics'] >= 3
    heard = np.array([stamp_ns(m.header.stamp) for m in received])
    missing = np.setdiff1d(heard[heard <= ns[-1]], ns)
    assert len(heard) and not len(missing), f'{len(missing)} states heard here not in the bag'
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages())
        bag = yaml.safe_load({m.name: m.metadata for m in reader.iter_metadata()}['rosbag2']
                             ['serialized_metadata'])
    assert len(decoded) == sum(counts.values())
    recorder = [s for _, c, _, m in decoded if c.topic == '/diagnostics' for s in m.status
                if s.name == '/occupant_node_recorder']
    assert recorder, 'the recorder\'s own status is in the file'
    custom = bag['custom_data']
    assert custom['recorder.dropped_queue_full'] == custom['recorder.dropped_write_error'] == '0'
    assert int(custom['recorder.written']) == sum(counts.values())


def test_a_recorder_held_up_by_a_loaded_machine_loses_no_state(probe, tmp_path, monkeypatch):
    """The recorder's process stopped for HELD_UP_S (as a loaded machine may stop it), then
    let go: the node's reliable writer still holds what it missed, so every state heard here
    up to the bag's last is in the bag (with the writer's history at state_qos_depth, 10, 44
    of them were lost). The states published during a hold-up are counted by their stamps,
    whenever they arrive here; a hold-up in which the node published too few to put the
    claim to the test (now and then the node stops with its recorder: docs/recording.md) is
    made again."""
    with recording_node(probe, tmp_path, monkeypatch) as (node, path, received, arrays):
        probe.wait_for(lambda: (recorder_received(arrays, '/occupant/state') >= 1000
                                and recorder_pid(arrays)) or not node.alive(), 120,
                       'the recorder taking a second of states')
        assert node.alive(), node.output()
        recorder, holds = recorder_pid(arrays), []
        for _ in range(HOLD_UPS):
            held_ns = time.time_ns()
            os.kill(recorder, signal.SIGSTOP)
            try:
                resume = time.monotonic() + HELD_UP_S
                probe.wait_for(lambda: time.monotonic() > resume, 30, 'the hold-up')
            finally:
                os.kill(recorder, signal.SIGCONT)
            let_go_ns = time.time_ns()
            probe.wait_for(lambda: (received and stamp_ns(received[-1].header.stamp) > let_go_ns)
                           or not node.alive(), 30, 'a state stamped after the hold-up')
            stamps = np.array([stamp_ns(m.header.stamp) for m in received])
            holds.append((held_ns, int(((stamps >= held_ns) & (stamps <= let_go_ns)).sum())))
            if holds[-1][1] >= AT_RISK:
                break
        # then until the recorder has taken a second more than it had when let go
        target = (recorder_received(arrays, '/occupant/state')
                  + sum(count for _, count in holds) + 1000)
        probe.wait_for(lambda: recorder_received(arrays, '/occupant/state') >= target
                       or not node.alive(), 120, 'the recorder catching up')
        assert node.alive(), node.output()
        status = node.stop()
    assert status == 0, node.log_path.read_text()
    assert holds[-1][1] >= AT_RISK, (f'the node published {[count for _, count in holds]} states '
                                 f'in {len(holds)} hold-ups of its recorder')
    with AnyReader([path]) as reader:
        ns = np.array([stamp_ns(reader.deserialize(raw, c.msgtype).header.stamp)
                       for c, _, raw in reader.messages() if c.topic == '/occupant/state'])
    heard = np.array([stamp_ns(m.header.stamp) for m in received])
    assert np.all(np.diff(ns) > 0)
    assert holds[0][0] > ns[0], 'the bag began before the hold-up'
    missing = np.setdiff1d(heard[(heard >= ns[0]) & (heard <= ns[-1])], ns)
    assert not len(missing), (f'{len(missing)} states heard here not in the bag, from '
                              f'{(missing[0] - ns[0]) / 1e9:.3f} s into it')
