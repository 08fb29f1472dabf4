"""One rule live and offline: the node's recording, replayed by the offline engine, gives the
comfort figures and the health exposure the node published (within 1 %), up to the same
instant."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from helpers.comfort_rounds import last_whole_round
from helpers.graph import Probe, recorder_listens, stamp_s
from seat_occupant_sim import contract
from test_bag_fixtures import occupant_msgs

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])
LIVE_RATE_HZ = 200
LIVE_SECONDS = 12
LIVE_SAMPLES = LIVE_SECONDS * LIVE_RATE_HZ
# The player plays the log at half its pace: every margin the node has against a stall (its
# input.delay_s, stepping.max_catchup_s, both in log time under use_sim_time) is then twice as
# long in wall time. What the test compares is in log time and does not change with the pace.
PLAYER_SPEED = 0.5


# What a loaded machine does to a process now and then, here on purpose: the node's next
# tick steps the whole stall at once, and its recording must still hold the input all along.
STALLS = 3
STALL_S = 0.3


def hold_up(pid: int, seconds: float) -> None:
    """Stop the process for ``seconds``."""
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(seconds)
    finally:
        os.kill(pid, signal.SIGCONT)


def test_replay_of_a_node_recording_gives_the_nodes_comfort(tmp_path, monkeypatch):
    occupant_msgs()
    from helpers.node_process import NodeProcess
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.model import load_config_file
    from seat_occupant_sim.offline import rate_samples
    from seat_occupant_sim.seat_motion import SeatFrame
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    probe = Probe('parity_probe')
    comfort = probe.listen(occupant_msgs().RideComfort, '/occupant/ride_comfort')
    path = tmp_path / 'drive.mcap'
    try:
        # stalls are caught up, not dropped (a dropped backlog is model time the node never
        # stepped, a gap in the recording that the replay steps through)
        with NodeProcess(tmp_path, recording__enabled=True, recording__path=str(path),
                         excitation__frequency_hz=4.0,
                         stepping__max_catchup_s=1.0) as node:
            probe.wait_for(lambda: any(m.location == 'seat' for m in comfort), 120,
                           'live seat comfort')
            for _ in range(STALLS):
                hold_up(node.process.pid, STALL_S)
                time.sleep(STALL_S)
            probe.wait_for(lambda: any(m.location == 'seat' and m.duration_s > 4.0
                                       for m in comfort), 120, '4 s of live seat comfort')
            assert node.stop() == 0, node.output()
    finally:
        probe.close()
    with AnyReader([path]) as reader:
        comfort = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                   if c.topic == '/occupant/ride_comfort']
        exposure = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                    if c.topic == '/occupant/health_exposure']
        stepping = [kv for c, _, raw in reader.messages() if c.topic == '/diagnostics'
                    for s in reader.deserialize(raw, c.msgtype).status
                    if s.name.endswith('stepping') for kv in s.values]
    skipped = max([float(kv.value) for kv in stepping if kv.key == 'skipped_model_time_s'],
                  default=0.0)
    assert skipped == 0.0, f'the node dropped {skipped} s of backlog: a stall of over 1 s'
    # the newest round held whole with its exposure (published after the round's comfort)
    exposed = {(m.header.stamp.sec, m.header.stamp.nanosec) for m in exposure}
    last = last_whole_round([m for m in comfort
                             if (m.header.stamp.sec, m.header.stamp.nanosec) in exposed])
    assert set(last) == {'seat', 'head', 'torso'}            # internal source: vertical only
    stamp = last['seat'].header.stamp
    until_ns = stamp.sec * 10**9 + stamp.nanosec
    log = read_seat_motion(path, topic='/occupant/seat_input')
    chunks = [(b.t_ns[b.t_ns <= until_ns], b.xyz[b.t_ns <= until_ns]) for b in log.blocks()]
    intervals = np.diff(np.concatenate([t for t, _ in chunks]))
    assert intervals.max() < 1.5 * np.median(intervals), 'a hole in the recorded input'
    # the node's own seat input reads +g on z at rest (REP 145): its vertical is z from the
    # first sample, as the internal source stepped the model (auto would leave 2 s out)
    figures, _, problems = rate_samples(chunks, *load_config_file('config/occupant.yaml'),
                                        frame=SeatFrame('z'))
    assert problems == []
    assert last['seat'].duration_s > 3.0
    for location in ('seat', 'head', 'torso'):
        live, offline = last[location], figures[location]
        assert offline.duration_s == pytest.approx(live.duration_s, abs=0.01)
        assert offline.a_w == pytest.approx(live.a_w, rel=0.01), location
        assert offline.vdv == pytest.approx(live.vdv, rel=0.01), location
    from seat_occupant_sim.comfort.health import assess_meter_figures
    live, = [m for m in exposure if m.header.stamp == stamp]
    offline = assess_meter_figures(figures)
    assert (live.axes, live.dominant_axis) == ('z', offline.dominant.axis)
    assert offline.exposure_s == pytest.approx(live.exposure_s, abs=0.01)
    assert offline.a8_m_s2 == pytest.approx(live.a8, rel=0.01)
    assert offline.vdv_exposure == pytest.approx(live.vdv, rel=0.01)


# The sensor on the seat surface (the default), and on the floor under a car seat's cushion
# (input.mounting floor: the seat surface is then the pelvis on it, the input rated as floor).
MOUNTINGS = [{}, {'input.mounting': 'floor', 'seat.preset': 'car_cushion'}]


@pytest.mark.parametrize('mounting', MOUNTINGS, ids=['seat', 'floor'])
def test_live_player_into_the_node_under_sim_time_gives_the_offline_figures(tmp_path,
                                                                           monkeypatch,
                                                                           mounting):
    """The same logged drive (a) offline through the engine and (b) live through the player
    (replay --live --clock) into occupant_node under use_sim_time: every sample taken and
    stepped on (the seat acceleration the model saw is the offline one), settled running peak
    ARs within 0.5 %, comfort a_w within 1 %; on the floor the SEAT value within 0.5 %."""
    occupant_msgs()
    from helpers.cli import play_live
    from helpers.node_process import NodeProcess
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.comfort.seat_value import seat_value_percent
    from seat_occupant_sim.model import model_from_options
    from seat_occupant_sim.model.options import read_config_options
    from seat_occupant_sim.offline import rate_samples, ReplayOptions, run_replay
    from test_bag_fixtures import GRAVITY, imu, T0_NS, write_foreign
    model = model_from_options({**read_config_options('config/occupant.yaml'), **mounting})
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    # 12 s of 5 Hz, 2 m/s^2 at 200 Hz, a vehicle IMU's rate class (comfort comes from the
    # model's substeps whatever the rate). At 500 Hz and more, rclpy's executor, which also
    # runs the sim-time ticks, fell behind the best-effort input on this loaded 2-core VM.
    stamps = T0_NS + np.arange(LIVE_SAMPLES, dtype=np.int64) * (10**9 // LIVE_RATE_HZ)
    values = 2.0 * np.sin(2 * np.pi * 5.0 * (stamps - T0_NS) * 1e-9) + GRAVITY
    log = write_foreign(tmp_path / 'bag', {'/seat/imu': [(int(t) + 250_000, imu(int(t), float(z)))
                                                        for t, z in zip(stamps, values)]})
    record = tmp_path / 'node.mcap'
    probe = Probe('parity_live_probe')
    states = probe.listen(occupant_msgs().OccupantState, '/occupant/state')
    # Under sim time /clock (rclpy keeps only its newest) runs ahead of samples still queued
    # in the executor: 55 ms at the 99th percentile, 65 ms at most at load 4.5 on this 2-core
    # VM (over 200 ms once at load 8), in wall time at full pace. The node steps delay_s behind
    # the clock so that none comes late (input.delay_s's purpose), and catches up after a stall
    # of the executor instead of dropping the backlog (stepping.max_catchup_s), which a replay
    # must not skip; at PLAYER_SPEED both margins are longer in wall time (0.4 s and 2 s).
    # Not more delay: the friction model remembers its start, and a 0.5 s head before the
    # first sample (seat held at that sample's 2.5 mm/s^2) moved the settled thorax peak 0.9 %.
    delay_s = 0.2
    try:
        # a deep input queue: a loaded machine can hold the executor up for longer than the
        # default depth lasts, and the oldest samples are then dropped unreported
        with NodeProcess(tmp_path, excitation__source='topic', use_sim_time=True,
                         input__delay_s=delay_s, stepping__max_catchup_s=1.0,
                         input__qos_depth=4000,
                         recording__enabled=True, recording__path=str(record),
                         **{k.replace('.', '__'): v for k, v in mounting.items()}) as node:
            # the node steps from its first /clock only once its recorder listens: play when
            # it does (a loaded machine's recorder can take longer than the player's head)
            probe.wait_for(lambda: probe.node.count_subscribers('/seat/imu')
                           and recorder_listens(probe), 60,
                           'the node up, subscribed and its recorder listening')
            # the node and its recorder both hear /seat/imu: play once both matched
            done = play_live(log, DOMAIN, timeout=180, speed=PLAYER_SPEED, subscribers=2)
            # the node has stepped up to the log's last clock (delay_s behind it)
            last_s = stamps[-1] * 1e-9 - delay_s - 0.02
            probe.wait_for(lambda: states and stamp_s(states[-1]) >= last_s, 60,
                           'states up to the end of the log')
            assert node.stop() == 0, node.output()
    finally:
        probe.close()
    assert done.returncode == 0, done.stderr + done.stdout
    assert 'playing anyway' not in done.stderr, done.stderr
    with AnyReader([record]) as reader:
        decoded = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in
                   reader.messages() if c.topic in ('/occupant/ride_comfort',
                                                    '/occupant/acceleration_ratios',
                                                    '/occupant/state', '/diagnostics')]
    inputs = [{kv.key: kv.value for kv in s.values} for topic, m in decoded
              if topic == '/diagnostics' for s in m.status if s.name.endswith('seat input')]
    assert inputs, 'no seat input diagnostics recorded'
    stepping = [{kv.key: kv.value for kv in s.values} for topic, m in decoded
                if topic == '/diagnostics' for s in m.status if s.name.endswith('stepping')]
    assert float(stepping[-1]['skipped_model_time_s']) == 0.0, stepping[-1]
    # Diagnostics follow sim time, so the last one comes while the log still plays.
    last = inputs[-1]
    # the node heard the drive from its first sample: a start it missed shifts the vertical
    # search and the start of the seat motion, which no gap count shows
    assert int(last['first_sample_stamp_ns']) == stamps[0], last
    assert int(last['accepted']) > 0.8 * LIVE_SAMPLES, last
    assert (last['late_samples'], last['lost_in_transport'], last['rejected_total'],
            last['gaps'], last['missing_samples']) == ('0', '0', '0', '0', '0'), last
    out = tmp_path / 'offline.mcap'
    summary = run_replay(log, *model, options=ReplayOptions(out=out))
    # one search on the same samples: the node found the vertical where the replay did
    found_s = summary.seat_input['vertical_found_after_s']
    assert float(last['vertical_found_after_s']) == pytest.approx(found_s, abs=1e-6), last
    assert int(last['left_out_samples']) == summary.seat_input['left_out_samples'], last
    with AnyReader([out]) as reader:
        offline = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in
                   reader.messages() if c.topic in ('/occupant/acceleration_ratios',
                                                    '/occupant/state')]

    def stamp_ns(m):
        return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
    # Lossless: the seat acceleration the live model stepped on is the offline one (offline
    # states sit at the samples, the node interpolates between them by stamp), from the first
    # sample to the end of the log; a lost sample shows as a chord (25 mm/s^2 across a 10 ms
    # gap), a late one as a held value (up to 0.3 m/s^2).
    live_states = [m for topic, m in decoded if topic == '/occupant/state']
    offline_states = [m for topic, m in offline if topic == '/occupant/state']
    live_t = np.array([stamp_ns(m) for m in live_states])
    live_seat = np.array([m.seat_acceleration for m in live_states])
    on_log = (live_t >= stamps[0]) & (live_t <= stamps[-1])
    assert on_log.sum() > 0.5 * LIVE_SAMPLES           # a tick after a stall steps several
    offline_seat = np.array([m.seat_acceleration for m in offline_states])
    atol = 5e-3
    if mounting:
        # On the floor the seat surface is the model's pelvis: not linear between samples (the
        # chord is off by at most max|second difference| / 8), and it carries the model's own
        # history: the live model ran the heartbeat for the 2 s of the vertical search before
        # the first offline state, which moves the pelvis by up to 0.019 m/s^2 (measured: the
        # model at rest, and the settled difference here), held to 0.03.
        on_log &= live_t >= stamp_ns(offline_states[0])
        atol += np.abs(np.diff(offline_seat, 2)).max() / 8 + 0.03
    expected = np.interp(live_t[on_log], [stamp_ns(m) for m in offline_states], offline_seat)
    np.testing.assert_allclose(live_seat[on_log], expected, atol=atol)
    live_comfort = last_whole_round([m for topic, m in decoded
                                     if topic == '/occupant/ride_comfort'])
    live_ratios = [m for topic, m in decoded if topic == '/occupant/acceleration_ratios']
    offline_ratios = [m for topic, m in offline if topic == '/occupant/acceleration_ratios']
    # Comfort over the same stretch of drive. The live meters rate from model time 0, which
    # the node put DELAY_S before the first sample, and the seat is at rest until the vertical
    # is found (the head at rest adds nothing to the rated energy a_w^2 * duration, which is
    # what is compared), up to the last tick they were fed; the replay starts at that sample.
    origin_ns = stamp_ns(live_states[0]) - round(live_states[0].sim_time * 1e9)
    until_ns = origin_ns + round(live_comfort['seat'].duration_s * 1e9)
    chunks = [(b.t_ns[b.t_ns <= until_ns], b.xyz[b.t_ns <= until_ns])
              for b in read_seat_motion(log).blocks()]
    figures, _, problems = rate_samples(chunks, *model)
    assert problems == [] and live_comfort['seat'].duration_s > 8.0
    head_s = (stamp_ns(offline_states[0]) - origin_ns) * 1e-9
    assert 0.0 < head_s - found_s <= delay_s + 0.01
    floor = (contract.FLOOR_LOCATION,) if mounting else ()
    assert (contract.FLOOR_LOCATION in live_comfort) == (contract.FLOOR_LOCATION in figures) \
        == bool(mounting)
    for location in contract.VERTICAL_LOCATIONS + floor:
        live, offline_figures = live_comfort[location], figures[location]
        assert live.duration_s - offline_figures.duration_s == pytest.approx(head_s, abs=0.01)
        live_energy_a_w = live.a_w * np.sqrt(live.duration_s / offline_figures.duration_s)
        assert live_energy_a_w == pytest.approx(offline_figures.a_w, rel=0.01), (
            location, live.a_w, live_energy_a_w, offline_figures.a_w, head_s)

    def at(messages, t_ns):
        return min(messages, key=lambda m: abs(stamp_ns(m) - t_ns))
    # Settled: steady 2 s windows, well after the start transient.
    for t_s in (8.0, 9.0, 10.0):
        t_ns = int(stamps[0]) + int(t_s * 1e9)
        live, offline_ratio = at(live_ratios, t_ns), at(offline_ratios, t_ns)
        np.testing.assert_allclose(live.peak, offline_ratio.peak, rtol=0.005)
    # the SEAT value: the energies' shared head cancels in the ratio
    offline_seat_value = seat_value_percent(figures)
    if mounting:
        assert live_comfort['seat'].seat_percent == pytest.approx(offline_seat_value, rel=0.005)
    else:
        assert offline_seat_value is None and live_comfort['seat'].seat_percent == 0.0
