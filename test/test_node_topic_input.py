"""occupant_node driven by sensor_msgs/Imu from another process, good and bad samples."""

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray

from helpers.graph import newest_values, stamp_s
from helpers.node_process import NodeProcess
from helpers.seat_publisher import G, ImuSinusoid
from seat_occupant_msgs.msg import AccelerationRatios, OccupantState
from seat_occupant_sim.model import load_config_file, run_sweep

TOPIC_MODE = dict(excitation__source='topic', input__frame_id='seat')


def test_imu_sinusoid_with_gravity_gives_the_sweep_ratios(tmp_path, probe):
    params, integration = load_config_file('config/occupant.yaml')
    expected = run_sweep(params, integration, [5.0], g=1.0, ratio='peak').ratios[0]
    states = probe.listen(OccupantState, 'occupant/state')
    ratios = probe.listen(AccelerationRatios, 'occupant/acceleration_ratios')
    ImuSinusoid(probe)
    # samples up to 0.2 s late (a loaded machine) still arrive before the model needs them,
    # and stalls are caught up: the seat the model steps on is the sinusoid sent
    with NodeProcess(tmp_path, **TOPIC_MODE, input__delay_s=0.2,
                     stepping__max_catchup_s=1.0) as node:
        probe.wait_for(lambda: any(m.seat_acceleration != 0.0 for m in states), 60, 'input')
        start = next(m.sim_time for m in states if m.seat_acceleration != 0.0)
        probe.wait_for(lambda: states[-1].sim_time > start + 8.0, 60, '8 s on the input')
        count = len(ratios)
        probe.wait_for(lambda: len(ratios) > count + 2, 60, 'ratios')
        assert node.alive()
    latest = ratios[-1]
    assert latest.seat_peak == pytest.approx(G, rel=0.01), 'gravity removed, 1 g peak'
    assert latest.peak[0] == pytest.approx(expected[0], rel=0.01)


def test_bad_samples_are_rejected_counted_and_never_reach_the_model(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    seat = ImuSinusoid(probe, rate_hz=200.0)
    with NodeProcess(tmp_path, **TOPIC_MODE, input__max_rate_hz=400.0) as node:
        probe.wait_for(lambda: states and states[-1].sim_time > 1.0, 60, 'running on input')
        bad = [(0, math.nan, None, 'non_finite'), (0, math.inf, None, 'non_finite'),
               (0, 1e6, None, 'absurd'),
               (-2 * 10**8, G, None, 'out_of_order'),     # older than the newest
               (60 * 10**9, G, None, 'future'),           # a minute in the future
               (0, G, 'base_link', 'wrong_frame')]
        for offset_ns, z, frame, reason in bad:
            # The input QoS keeps only the newest sample: one the next overwrote before the
            # node took it is sent again, until the node's own count shows it taken.
            key = f'rejected_{reason}'
            before = int(newest_values(diagnostics, 'seat input').get(key, 0))

            def send_and_check(offset_ns=offset_ns, z=z, frame=frame, key=key, before=before):
                seat.publish(probe.node.get_clock().now().nanoseconds + offset_ns, z, frame)
                probe.executor.spin_once(timeout_sec=0.2)
                return int(newest_values(diagnostics, 'seat input').get(key, 0)) > before
            probe.wait_for(send_and_check, 60, f'the node counting a sample {key}')
        now = probe.node.get_clock().now().nanoseconds
        for i in range(2000):                      # a flood: 2000 samples 10 ns apart
            seat.publish(now + 10 * i, G)
        probe.wait_for(lambda: int(newest_values(diagnostics, 'seat input')
                                   .get('rejected_flood', 0)) >= 1, 60, 'the flood counted')
        assert node.alive(), node.output()
        counts = newest_values(diagnostics, 'seat input')
    for reason in ('non_finite', 'absurd', 'out_of_order', 'future', 'wrong_frame', 'flood'):
        assert int(counts[f"rejected_{reason}"]) >= 1, (reason, sorted(counts.items()))
    accel = np.array([m.acceleration for m in states] + [[m.seat_acceleration] * 6
                                                           for m in states])
    assert np.isfinite(accel).all()
    assert np.abs(accel).max() < 10 * G, 'no impossible sample reached the model'
    output = node.output()
    assert 'rejected (NON_FINITE:' in output and 'rejected (ABSURD:' in output


def test_stale_input_is_reported_and_the_seat_is_taken_at_rest(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    seat = ImuSinusoid(probe)
    with NodeProcess(tmp_path, **TOPIC_MODE, input__timeout_s=0.3) as node:
        probe.wait_for(lambda: states and states[-1].sim_time > 1.0, 60, 'running on input')
        seat.paused = True
        # in the node's own stamps: every state a second past the last sample sent (three
        # times the timeout) has the seat at rest
        at_rest_s = seat.last_stamp_ns * 1e-9 + 1.0
        probe.wait_for(lambda: 'stale' in newest_values(diagnostics, 'seat input')
                       .get('_message', '') and sum(stamp_s(m) > at_rest_s for m in states)
                       >= 50, 60, 'stale reported and 50 states a second past the last sample')
        assert node.alive()
        recent = [m for m in states if stamp_s(m) > at_rest_s]
        assert all(m.seat_acceleration == 0.0 for m in recent)
        seat.paused = False
        count = len(states)
        probe.wait_for(lambda: any(m.seat_acceleration != 0.0 for m in states[count:]), 60,
                       'input resumes')
