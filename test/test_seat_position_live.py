"""One rule live and offline for a seat away from the sensor: the vehicle drive in closed form
(helpers/rigid_drive.py, an Imu at 200 Hz logged by rosbags' writer) played live (replay
--live --clock) into occupant_node under sim time with input.seat_position_m, and the same log
replayed offline with --seat-position: the seat acceleration the live model stepped on is the
offline one, and the comfort of seat, head, torso and the seat's pitch agree within 0.5 %."""

import os

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from helpers.cli import play_live
from helpers.comfort_rounds import last_whole_round
from helpers.graph import recorder_listens
from helpers.rigid_drive import SEAT_R, write_drive
from test_bag_fixtures import occupant_msgs, REPO

DOMAIN = int(os.environ['ROS_DOMAIN_ID'])
RATE_HZ, SECONDS = 200, 12
SEAT = tuple(SEAT_R.tolist())
# As the player parity test: the log played at half its pace, so the node's margins against a
# stall (input.delay_s, stepping.max_catchup_s, in log time) are twice as long in wall time.
PLAYER_SPEED = 0.5


def _stamp_ns(m) -> int:
    return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec


def test_live_seat_position_equals_the_offline_replay(tmp_path, monkeypatch, probe):
    from helpers.node_process import NodeProcess
    from seat_occupant_sim.bag import read_seat_motion
    from seat_occupant_sim.model import load_config_file
    from seat_occupant_sim.offline import rate_samples, ReplayOptions, run_replay
    from seat_occupant_sim.seat_motion import SeatFrame
    from seat_occupant_sim.seat_motion.seat_position import SeatPosition
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    log = write_drive(tmp_path / 'bag', 'imu', rate_hz=RATE_HZ, duration_s=SECONDS)
    blocks = list(read_seat_motion(log).blocks())
    first_sample_ns, last_sample_ns = int(blocks[0].t_ns[0]), int(blocks[-1].t_ns[-1])
    record = tmp_path / 'node.mcap'
    states = probe.listen(occupant_msgs().OccupantState, '/occupant/state')
    delay_s = 0.2                  # as the player parity test: sim time runs ahead of samples
    # and a deep input queue: a stalled executor drops the oldest unreported
    with NodeProcess(tmp_path, excitation__source='topic', use_sim_time=True,
                     input__delay_s=delay_s, stepping__max_catchup_s=1.0, input__axis='z',
                     input__qos_depth=4000,
                     input__seat_position_m=list(SEAT), recording__enabled=True,
                     recording__path=str(record)) as node:
        probe.wait_for(lambda: probe.node.count_subscribers('/seat/imu')
                       and recorder_listens(probe), 60,
                       'the node subscribed and its recorder listening')
        refused, = probe.set_parameters('occupant_node', input__seat_position_m=[30.0, 0.0, 0.0])
        assert not refused.successful and 'at most 10' in refused.reason, refused.reason
        refused, = probe.set_parameters('occupant_node', input__seat_position_m=[1.0, 2.0])
        assert not refused.successful and 'must be 3 numbers' in refused.reason
        # the node and its recorder both hear /seat/imu: play once both matched
        done = play_live(log, DOMAIN, timeout=180, speed=PLAYER_SPEED, subscribers=2)
        # the node has stepped up to the log's last clock (delay_s behind it)
        last_ns = last_sample_ns - round((delay_s + 0.02) * 1e9)
        probe.wait_for(lambda: states and _stamp_ns(states[-1]) >= last_ns, 60,
                       'states up to the end of the log')
        assert node.stop() == 0, node.output()
    assert done.returncode == 0, done.stderr + done.stdout
    with AnyReader([record]) as reader:
        decoded = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in
                   reader.messages() if c.topic in ('/occupant/ride_comfort',
                                                    '/occupant/state', '/diagnostics')]
    inputs = [{kv.key: kv.value for kv in s.values} for topic, m in decoded
              if topic == '/diagnostics' for s in m.status if s.name.endswith('seat input')]
    stepping = [{kv.key: kv.value for kv in s.values} for topic, m in decoded
                if topic == '/diagnostics' for s in m.status if s.name.endswith('stepping')]
    assert 'seat at (+1.500, +0.400, +0.300) m' in inputs[-1]['seat_position'], inputs[-1]
    assert float(stepping[-1]['skipped_model_time_s']) == 0.0, stepping[-1]
    assert int(inputs[-1]['first_sample_stamp_ns']) == first_sample_ns, inputs[-1]  # no lost start
    assert (inputs[-1]['late_samples'], inputs[-1]['lost_in_transport'], inputs[-1]['gaps'],
            inputs[-1]['missing_samples']) == ('0', '0', '0', '0'), inputs[-1]
    out = tmp_path / 'offline.mcap'
    model = load_config_file(REPO / 'config' / 'occupant.yaml')
    run_replay(log, *model, axis='z', options=ReplayOptions(out=out, seat_position_m=SEAT))
    with AnyReader([out]) as reader:
        offline_states = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                          if c.topic == '/occupant/state']
    live_states = [m for topic, m in decoded if topic == '/occupant/state']
    live_t = np.array([_stamp_ns(m) for m in live_states])
    offline_t = np.array([_stamp_ns(m) for m in offline_states])
    on_log = (live_t >= offline_t[0]) & (live_t <= offline_t[-1])
    assert on_log.sum() > 0.5 * RATE_HZ * SECONDS
    # the seat's vertical, lever arm included (3 m/s^2 of it): offline states sit at the
    # samples, the node interpolates between them by stamp (chord error < 1 mm/s^2 here)
    expected = np.interp(live_t[on_log], offline_t,
                         [m.seat_acceleration for m in offline_states])
    np.testing.assert_allclose([m.seat_acceleration for m in np.array(live_states)[on_log]],
                               expected, atol=5e-3)
    # Comfort over the same stretch, energy-compared (the live meters start delay_s before
    # the first sample, at rest), as the player parity test does.
    live = last_whole_round([m for topic, m in decoded if topic == '/occupant/ride_comfort'])
    origin_ns = _stamp_ns(live_states[0]) - round(live_states[0].sim_time * 1e9)
    until_ns = origin_ns + round(live['seat'].duration_s * 1e9)
    chunks = [(b.t_ns[b.t_ns <= until_ns],
               np.hstack((b.xyz, b.angular))[b.t_ns <= until_ns])
              for b in read_seat_motion(log).blocks()]
    figures, _, problems = rate_samples(chunks, *model, frame=SeatFrame('z'),
                                        position=SeatPosition(SEAT))
    assert problems == [] and live['seat'].duration_s > 8.0
    for location in ('seat', 'head', 'torso', 'seat_ry', 'seat_rx'):
        live_energy_a_w = live[location].a_w * np.sqrt(live[location].duration_s
                                                       / figures[location].duration_s)
        assert live_energy_a_w == pytest.approx(figures[location].a_w, rel=0.005), (
            location, live[location].a_w, live_energy_a_w, figures[location].a_w)
