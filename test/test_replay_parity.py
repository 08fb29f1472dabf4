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


def test_live_player_into_the_node_under_sim_time_gives_the_offline_figures(tmp_path,
                                                                           monkeypatch):
    """The same logged drive (a) offline through the engine and (b) live through the player
    (replay --live --clock) into occupant_node under use_sim_time: running peak ARs within
    0.5 %, comfort a_w within 1 %."""
    occupant_msgs()
    import subprocess
    import sys
    from helpers.node_process import EXECUTABLE, NodeProcess
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.model import load_config_file
    from seat_occupant_sim.offline import ReplayOptions, rate_samples, run_replay
    from test_bag_fixtures import imu_log, REPO, ros_env
    if not EXECUTABLE.exists():
        pytest.skip('occupant_node is not installed (colcon build)')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    log = imu_log(tmp_path / 'bag', count=7000)                 # 7 s of 5 Hz, 2 m/s^2, 1 kHz
    record = tmp_path / 'node.mcap'
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    graph = rclpy.create_node('parity_live_probe', context=context)
    try:
        with NodeProcess(tmp_path, excitation__source='topic', use_sim_time=True,
                         recording__enabled=True, recording__path=str(record)) as node:
            deadline = time.monotonic() + 40
            while time.monotonic() < deadline and not (graph.count_subscribers('/seat/imu')
                                                       and graph.count_subscribers(
                                                           '/occupant/state')):
                time.sleep(0.2)
            code = 'import sys; from seat_occupant_sim.cli import main; sys.exit(main())'
            done = subprocess.run([sys.executable, '-c', code, 'replay', str(log), '--live',
                                   '--clock', '200', '--delay', '2.5'], cwd=REPO,
                                  env=ros_env(DOMAIN), capture_output=True, text=True,
                                  timeout=90)
            time.sleep(1.0)
            assert node.stop() == 0, node.output()
    finally:
        graph.destroy_node()
        rclpy.try_shutdown(context=context)
    assert done.returncode == 0, done.stderr + done.stdout
    with AnyReader([record]) as reader:
        decoded = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in
                   reader.messages() if c.topic in ('/occupant/ride_comfort',
                                                    '/occupant/acceleration_ratios',
                                                    '/diagnostics')]
    accepted = [int(kv.value) for topic, m in decoded if topic == '/diagnostics'
                for s in m.status if s.name.endswith('seat input') for kv in s.values
                if kv.key == 'accepted']
    assert accepted and accepted[-1] == 7000, f'the node took {accepted[-1:]} of 7000 samples'
    live_comfort = {m.location: m for topic, m in decoded if topic == '/occupant/ride_comfort'}
    live_ratios = [m for topic, m in decoded if topic == '/occupant/acceleration_ratios']
    stamp = live_comfort['seat'].header.stamp
    until_ns = stamp.sec * 10**9 + stamp.nanosec
    assert live_comfort['seat'].duration_s > 4.0
    chunks = [(b.t_ns[b.t_ns <= until_ns], b.xyz[b.t_ns <= until_ns])
              for b in read_seat_motion(log).blocks()]
    figures, _, _ = rate_samples(chunks, *load_config_file('config/occupant.yaml'))
    for location in ('seat', 'head', 'torso', 'seat_x', 'seat_y', 'seat_total'):
        live = live_comfort[location]
        assert figures[location].a_w == pytest.approx(live.a_w, rel=0.01, abs=1e-6), location
    out = tmp_path / 'offline.mcap'
    run_replay(log, *load_config_file('config/occupant.yaml'), options=ReplayOptions(out=out))
    with AnyReader([out]) as reader:
        offline_ratios = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                          if c.topic == '/occupant/acceleration_ratios']

    def at(messages, t_ns):
        return min(messages, key=lambda m: abs(m.header.stamp.sec * 10**9
                                               + m.header.stamp.nanosec - t_ns))
    for t_s in (4.0, 5.0, 6.0):                                 # settled: steady 2 s windows
        t_ns = int(chunks[0][0][0]) + int(t_s * 1e9)
        live, offline = at(live_ratios, t_ns), at(offline_ratios, t_ns)
        np.testing.assert_allclose(live.peak, offline.peak, rtol=0.005)
