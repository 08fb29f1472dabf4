"""occupant_node with recording on: node -> recorder child -> MCAP -> independent readers."""

import os
import time

import numpy as np
import pytest
import rclpy
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from test_bag_fixtures import occupant_msgs

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])  # this test run's own domain (conftest.py)


@pytest.fixture
def graph():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    node = rclpy.create_node('bag_node_recording_probe', context=context)
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def test_node_recording_at_1khz_decodes_in_rosbags_and_mcap_with_nothing_dropped(graph,
                                                                                 tmp_path,
                                                                                 monkeypatch):
    occupant_msgs()
    from helpers.node_process import EXECUTABLE, NodeProcess
    if not EXECUTABLE.exists():
        pytest.skip('occupant_node is not installed (colcon build)')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    path = tmp_path / 'drive.mcap'
    with NodeProcess(tmp_path, publish_rate_hz=1000.0, recording__enabled=True,
                     recording__path=str(path)) as node:
        deadline = time.monotonic() + 40                     # node and recorder child up
        while time.monotonic() < deadline and not graph.count_subscribers('/occupant/state'):
            time.sleep(0.2)
        assert graph.count_subscribers('/occupant/state'), node.output()
        time.sleep(4.0)
        status = node.stop()
    output = node.log_path.read_text()
    assert status == 0, output
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        stamps = [reader.deserialize(raw, c.msgtype).header.stamp for c, _, raw in
                  reader.messages() if c.topic == '/occupant/state']
    assert counts['/occupant/state'] > 2000, (counts, output[-2000:])   # ~1 kHz for >3 s
    assert counts['/occupant/acceleration_ratios'] > 20
    assert counts['/occupant/ride_comfort'] >= 3 and counts['/diagnostics'] >= 3
    ns = np.array([s.sec * 10**9 + s.nanosec for s in stamps])
    assert np.all(np.diff(ns) > 0)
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
