"""The node never locks itself out: a hostile start on its input (finite readings that are not
gravity) is left out while the auto vertical is searched for, the clean ride after it moves the
states and gives the head AR of the sweep, and input.axis changed at run time applies at once;
no ~/reset anywhere. Over real DDS, asserted on what the node counts (/diagnostics)."""

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import AccelerationRatios, OccupantState
from seat_occupant_sim.model import BODY_NAMES, load_config_file, run_sweep

G = 9.80665
RATE_HZ = 200.0
HOSTILE_S = 1.0
TONE_HZ = 5.0
HEAD = BODY_NAMES.index('head')
# Samples up to 0.2 s late (a loaded machine) still arrive before the model needs them, and
# stalls are caught up, as in test_node_topic_input: the seat the model steps on is the ride.
TOPIC_MODE = dict(excitation__source='topic', input__frame_id='seat', input__delay_s=0.2,
                  stepping__max_catchup_s=1.0)


class HostileThenRide:
    """Imu at RATE_HZ stamped with the clock: for HOSTILE_S readings uniform in +-60 m/s^2 on
    each axis (finite, within the gate's limit, no gravity), then a 1 g tone at TONE_HZ on
    gravity along ``up`` (sensor axes, REP 145: +g upwards at rest). Starts paused."""

    def __init__(self, probe) -> None:
        self.probe = probe
        self.publisher = probe.node.create_publisher(Imu, 'seat/imu', 100)
        self.rng = np.random.default_rng(5)
        self.up = np.array([0.0, 0.0, 1.0])
        self.paused = True
        self.t0_ns = None
        self.hostile = 0
        probe.node.create_timer(1.0 / RATE_HZ, self.publish)

    def publish(self) -> None:
        if self.paused:
            return
        now_ns = self.probe.node.get_clock().now().nanoseconds
        self.t0_ns = self.t0_ns or now_ns
        t = (now_ns - self.t0_ns) * 1e-9
        if t < HOSTILE_S:
            x, y, z = self.rng.uniform(-60.0, 60.0, 3).tolist()
            self.hostile += 1
        else:
            x, y, z = (self.up * G * (1.0 + math.sin(2 * math.pi * TONE_HZ * t))).tolist()
        msg = Imu()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now_ns, 1_000_000_000)
        msg.header.frame_id = 'seat'
        linear = msg.linear_acceleration
        linear.x, linear.y, linear.z = x, y, z
        self.publisher.publish(msg)


def seat_input(diagnostics) -> dict:
    """The newest seat input status ({} before any)."""
    return newest_values(diagnostics, 'seat input')


def test_a_hostile_start_is_left_out_and_the_ride_after_it_gives_the_sweep_ratio(tmp_path,
                                                                                probe):
    params, integration = load_config_file('config/occupant.yaml')
    expected = run_sweep(params, integration, [TONE_HZ], g=1.0, ratio='peak').ratios[0][HEAD]
    states = probe.listen(OccupantState, 'occupant/state')
    ratios = probe.listen(AccelerationRatios, 'occupant/acceleration_ratios')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    ride = HostileThenRide(probe)
    with NodeProcess(tmp_path, **TOPIC_MODE) as node:
        probe.wait_for(lambda: probe.node.count_subscribers('/seat/imu') and states, 60,
                       'the node on its input')
        ride.paused = False
        probe.wait_for(lambda: seat_input(diagnostics).get('vertical_found_after_s'), 60,
                       'the vertical found')
        found = seat_input(diagnostics)
        probe.wait_for(lambda: any(m.seat_acceleration != 0.0 for m in states), 30,
                       'the seat moving')
        start = next(m.sim_time for m in states if m.seat_acceleration != 0.0)
        # the transient of a seat starting at once, then a whole 2 s ratio window of ride
        probe.wait_for(lambda: states[-1].sim_time > start + 5.0, 60, '5 s of ride')
        count = len(ratios)
        probe.wait_for(lambda: len(ratios) > count + 2, 10, 'ratios')
        recovered = ratios[-1].peak[HEAD]

        # The sensor is remounted lying on its side (gravity along -y) and input.axis set to
        # match, at run time: the next sample is on the new axis, no search, no reset.
        ride.paused = True
        left_out = int(seat_input(diagnostics)['left_out_samples'])
        result = probe.set_parameters('occupant_node', input__axis='-y')
        assert all(r.successful for r in result), [r.reason for r in result]
        ride.up = np.array([0.0, -1.0, 0.0])
        resumed = states[-1].sim_time
        ride.paused = False
        probe.wait_for(lambda: seat_input(diagnostics).get('vertical', '').startswith(
            'vertical: -y') and any(m.sim_time > resumed and m.seat_acceleration != 0.0
                                    for m in states), 30, 'the seat moving on -y')
        probe.wait_for(lambda: states[-1].sim_time > resumed + 5.0, 60, '5 s on -y')
        count = len(ratios)
        probe.wait_for(lambda: len(ratios) > count + 2, 10, 'ratios')
        remounted = ratios[-1].peak[HEAD]
        after = seat_input(diagnostics)
        model = newest_values(diagnostics, 'model')
        assert node.alive(), node.output()
    assert ride.hostile > 20           # a hostile second sent, at the rate this machine gave
    # the hostile second was accepted by the gate, left out by the search, never rejected
    assert int(found['left_out_samples']) >= ride.hostile * 0.8, found
    assert int(found['windows_not_steady']) >= 1, found
    assert float(found['vertical_found_after_s']) >= HOSTILE_S + 2.0 - 0.05, found
    assert found['rejected_total'] == '0' and found['rejected_no_vertical'] == '0', found
    assert 'auto (gravity found' in found['vertical'], found
    assert recovered == pytest.approx(expected, rel=0.03), (recovered, expected)
    # -y applied at once: not one sample more left out, the same ratio on the new axis
    assert int(after['left_out_samples']) == left_out, after
    assert remounted == pytest.approx(expected, rel=0.03), (remounted, expected)
    assert model['pending_until_reset'] == '' and model['divergence_resets'] == '0', model
    times = np.array([m.sim_time for m in states])
    assert np.all(np.diff(times) > 0), 'model time never restarted: no reset'
    assert 'seat input vertical: auto (gravity found' in node.output()
