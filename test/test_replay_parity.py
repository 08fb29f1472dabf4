"""One rule live and offline: the node's recording, replayed by the offline engine, gives the
comfort figures the node published (within 1 %), up to the same instant."""

import os
import time

import numpy as np
import pytest
import rclpy
from rosbags.highlevel import AnyReader

from test_bag_fixtures import occupant_msgs

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])


def test_replay_of_a_node_recording_gives_the_nodes_comfort(tmp_path, monkeypatch):
    occupant_msgs()
    from helpers.node_process import EXECUTABLE, NodeProcess
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.model import load_config_file
    from seat_occupant_sim.offline import rate_samples
    if not EXECUTABLE.exists():
        pytest.skip('occupant_node is not installed (colcon build)')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    graph = rclpy.create_node('parity_probe', context=context)
    path = tmp_path / 'drive.mcap'
    try:
        with NodeProcess(tmp_path, recording__enabled=True, recording__path=str(path),
                         excitation__frequency_hz=4.0) as node:
            deadline = time.monotonic() + 40
            while time.monotonic() < deadline and not graph.count_subscribers('/occupant/state'):
                time.sleep(0.2)
            time.sleep(6.0)
            assert node.stop() == 0, node.output()
    finally:
        graph.destroy_node()
        rclpy.try_shutdown(context=context)
    with AnyReader([path]) as reader:
        comfort = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                   if c.topic == '/occupant/ride_comfort']
        stepping = [kv for c, _, raw in reader.messages() if c.topic == '/diagnostics'
                    for s in reader.deserialize(raw, c.msgtype).status
                    if s.name.endswith('stepping') for kv in s.values]
    # a loaded machine may drop a backlog (stamps jump ahead of model time): the recording
    # then has a gap the replay steps through; that much duration differs, nothing else
    skipped = max([float(kv.value) for kv in stepping if kv.key == 'skipped_model_time_s'],
                  default=0.0)
    last = {m.location: m for m in comfort}
    assert set(last) == {'seat', 'head', 'torso'}            # internal source: vertical only
    stamp = last['seat'].header.stamp
    until_ns = stamp.sec * 10**9 + stamp.nanosec
    log = read_seat_motion(path, topic='/occupant/seat_input')
    chunks = [(b.t_ns[b.t_ns <= until_ns], b.xyz[b.t_ns <= until_ns]) for b in log.blocks()]
    figures, _, problems = rate_samples(chunks, *load_config_file('config/occupant.yaml'))
    assert problems == []
    assert last['seat'].duration_s > 3.0
    for location in ('seat', 'head', 'torso'):
        live, offline = last[location], figures[location]
        assert offline.duration_s == pytest.approx(live.duration_s, abs=0.01 + skipped)
        assert offline.a_w == pytest.approx(live.a_w, rel=0.01), location
        assert offline.vdv == pytest.approx(live.vdv, rel=0.01), location
