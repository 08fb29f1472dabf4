"""The generated messages work over real DDS between two processes."""

import time

import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy

from helpers.processes import start_python
from helpers.sample_messages import fields_of, sample_state
from seat_occupant_msgs.msg import AccelerationRatios, OccupantState, RideComfort


def test_body_index_constants():
    assert [OccupantState.HEAD, OccupantState.BACK, OccupantState.TORSO, OccupantState.THORAX,
            OccupantState.DIAPHRAGM, OccupantState.ABDOMEN] == list(range(6))
    assert OccupantState.NUM_BODIES == 6


@pytest.mark.parametrize('msg_type', [OccupantState, AccelerationRatios, RideComfort])
def test_messages_have_header_and_fixed_arrays(msg_type):
    fields = msg_type.get_fields_and_field_types()
    assert fields['header'] == 'std_msgs/Header'
    assert all(t.startswith('double[6]') for n, t in fields.items() if '[' in t), fields


def test_occupant_state_arrives_field_for_field_from_another_process():
    proc = start_python(['test/helpers/publish_sample_state.py', 'roundtrip/state'])
    rclpy.init()
    received = []
    try:
        node = rclpy.create_node('roundtrip_listener')
        node.create_subscription(OccupantState, 'roundtrip/state', received.append,
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        deadline = time.monotonic() + 30.0
        while not received and time.monotonic() < deadline and proc.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        rclpy.try_shutdown()
        proc.terminate()
        output = proc.communicate(timeout=10)[0]
    assert received, f'nothing arrived; publisher said:\n{output}'
    assert fields_of(received[0]) == fields_of(sample_state())
