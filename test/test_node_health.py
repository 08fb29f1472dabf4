"""The node's running health exposure (occupant/health_exposure, beside occupant/ride_comfort)
over real DDS: the exposure so far from the same figures as the comfort messages of the same
stamp, with the clause 7 factors, for the node's own excitation (vertical only) and for a
three-axis topic input."""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import HealthExposure, RideComfort
from test_node_seat_axes import LEAD_S, TiltedAccel

EIGHT_HOURS = 8 * 3600.0
K = {'x': 1.4, 'y': 1.4, 'z': 1.0}
LOCATION = {'x': 'seat_x', 'y': 'seat_y', 'z': 'seat'}


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _check_against_comfort(health, comfort) -> None:
    """Each health message against the comfort messages published with it (same stamp)."""
    by_stamp = {}
    for m in comfort:
        by_stamp.setdefault(_stamp(m), {})[m.location] = m
    checked = 0
    for h in health:
        same = by_stamp.get(_stamp(h), {})
        if not all(LOCATION[a] in same for a in h.axes):
            continue                  # its comfort messages were not all received
        assert list(h.k) == [1.4, 1.4, 1.0] and 'not the comfort factors' in h.factors
        assert h.exposure_s == same['seat'].duration_s
        for i, axis in enumerate('xyz'):
            assert h.a_w[i] == (same[LOCATION[axis]].a_w if axis in h.axes else 0.0)
        dominant = max(h.axes, key=lambda a: K[a] * same[LOCATION[a]].a_w)
        assert h.dominant_axis == dominant
        a8 = K[dominant] * same[LOCATION[dominant]].a_w * math.sqrt(h.exposure_s / EIGHT_HOURS)
        assert h.a8 == pytest.approx(a8, rel=1e-12)
        assert h.vdv == pytest.approx(max(K[a] * same[LOCATION[a]].vdv for a in h.axes),
                                      rel=1e-12)
        assert (h.exceeds_action, h.exceeds_limit) == (h.a8 > 0.5, h.a8 > 1.15)
        assert (h.vdv_exceeds_action, h.vdv_exceeds_limit) == (h.vdv > 9.1, h.vdv > 21.0)
        assert h.zone == ''           # seconds of exposure: under Figure B.1's 10 min
        checked += 1
    assert checked >= 3, f'{checked} health messages matched their comfort messages'


def test_running_exposure_of_the_nodes_own_excitation(tmp_path, probe):
    health = probe.listen(HealthExposure, 'occupant/health_exposure')
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    with NodeProcess(tmp_path) as node:
        probe.wait_for(lambda: len(health) >= 4, 90, 'four health messages')
        assert node.alive(), node.output()
    assert {h.axes for h in health} == {'z'}          # no horizontal input: z alone
    assert all(h.dominant_axis == 'z' for h in health)
    exposure = [h.exposure_s for h in health]
    assert exposure == sorted(exposure) and exposure[-1] > exposure[0]    # the time so far
    _check_against_comfort(health, comfort)


def test_running_exposure_of_a_three_axis_topic_input(tmp_path, probe):
    health = probe.listen(HealthExposure, 'occupant/health_exposure')
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    TiltedAccel(probe, Imu)
    # TiltedAccel sends each sample LEAD_S ahead of its stamp: the node must take them
    with NodeProcess(tmp_path, excitation__source='topic', input__type='imu',
                     input__max_future_s=2 * LEAD_S) as node:
        probe.wait_for(lambda: int(newest_values(diagnostics, 'seat input').get('accepted', 0))
                       > 100, 90, 'input flowing')
        assert probe.call(Trigger, '/occupant_node/reset', Trigger.Request()).success
        health.clear()
        comfort.clear()
        probe.wait_for(lambda: len(health) >= 4, 90, 'four health messages after the reset')
        assert node.alive(), node.output()
    assert {h.axes for h in health} == {'xyz'}
    _check_against_comfort(health, comfort)
