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
LIVE_RATE_HZ = 200
LIVE_SECONDS = 12
LIVE_SAMPLES = LIVE_SECONDS * LIVE_RATE_HZ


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
        # stalls of a loaded machine are caught up, not dropped: a dropped backlog is a gap in
        # the recording that the replay steps through at rest, and its a_w then differs
        with NodeProcess(tmp_path, recording__enabled=True, recording__path=str(path),
                         excitation__frequency_hz=4.0, stepping__max_catchup_s=1.0) as node:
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


# DDS delivery into rclpy's executor under sim time on a loaded 2-core VM: two reruns.
@pytest.mark.flaky(reruns=2)
def test_live_player_into_the_node_under_sim_time_gives_the_offline_figures(tmp_path,
                                                                           monkeypatch):
    """The same logged drive (a) offline through the engine and (b) live through the player
    (replay --live --clock) into occupant_node under use_sim_time: every sample sent taken,
    settled running peak ARs within 0.5 %."""
    occupant_msgs()
    import subprocess
    import sys
    from helpers.node_process import EXECUTABLE, NodeProcess
    from seat_occupant_sim.model import load_config_file
    from seat_occupant_sim.offline import ReplayOptions, run_replay
    from test_bag_fixtures import GRAVITY, imu, REPO, ros_env, T0_NS, write_foreign
    if not EXECUTABLE.exists():
        pytest.skip('occupant_node is not installed (colcon build)')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    # 12 s of 5 Hz, 2 m/s^2 at 200 Hz, a vehicle IMU's rate class (comfort comes from the
    # model's substeps whatever the rate). At 500 Hz and more, rclpy's executor, which also
    # runs the sim-time ticks, fell behind the best-effort input on this loaded 2-core VM.
    stamps = T0_NS + np.arange(LIVE_SAMPLES, dtype=np.int64) * (10**9 // LIVE_RATE_HZ)
    values = 2.0 * np.sin(2 * np.pi * 5.0 * (stamps - T0_NS) * 1e-9) + GRAVITY
    log = write_foreign(tmp_path / 'bag', {'/seat/imu': [(int(t) + 250_000, imu(int(t), float(z)))
                                                        for t, z in zip(stamps, values)]})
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
    accepted = [(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, int(kv.value))
                for topic, m in decoded if topic == '/diagnostics'
                for s in m.status if s.name.endswith('seat input') for kv in s.values
                if kv.key == 'accepted']
    assert accepted, 'no seat input diagnostics recorded'
    # Diagnostics follow sim time, so the last one comes while the log still plays. Between
    # two of them the node must take every sample the player sent (a few in flight either
    # way); a head lost while DDS discovery completes is allowed, as in test_bag_live.
    sent = [int(np.count_nonzero(stamps + 250_000 <= at_ns)) for at_ns, _ in accepted]
    taken = [count for _, count in accepted]
    assert len(taken) >= 4 and taken[-1] > 0.6 * LIVE_SAMPLES, (taken, sent)
    for i in range(1, len(taken)):
        assert abs((taken[i] - taken[i - 1]) - (sent[i] - sent[i - 1])) <= 10, (taken, sent)
    live_comfort = {m.location: m for topic, m in decoded if topic == '/occupant/ride_comfort'}
    live_ratios = [m for topic, m in decoded if topic == '/occupant/acceleration_ratios']
    assert live_comfort['seat'].duration_s > 4.0
    # Comfort parity (a_w within 1 %) is held by the recording test above; here the live run
    # loses a variable head of samples to DDS discovery on a loaded machine and its meters run
    # from the node's start, so only the settled running ratios are compared.
    out = tmp_path / 'offline.mcap'
    run_replay(log, *load_config_file('config/occupant.yaml'), options=ReplayOptions(out=out))
    with AnyReader([out]) as reader:
        offline_ratios = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                          if c.topic == '/occupant/acceleration_ratios']

    def at(messages, t_ns):
        return min(messages, key=lambda m: abs(m.header.stamp.sec * 10**9
                                               + m.header.stamp.nanosec - t_ns))
    # Settled: steady 2 s windows, well after the start transient of a live run that lost
    # its first samples to discovery.
    for t_s in (8.0, 9.0, 10.0):
        t_ns = int(stamps[0]) + int(t_s * 1e9)
        live, offline = at(live_ratios, t_ns), at(offline_ratios, t_ns)
        np.testing.assert_allclose(live.peak, offline.peak, rtol=0.005)
