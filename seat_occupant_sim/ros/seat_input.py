"""Seat motion from a topic: pick the vertical axis, remove gravity, hand it to TopicInput."""

from geometry_msgs.msg import AccelStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Imu

from seat_occupant_sim.seat_motion import SampleGate, TopicInput

MESSAGE_TYPES = {'imu': Imu, 'accel': AccelStamped}


def vertical_reading(msg, axis: str) -> float:
    """The chosen axis of linear acceleration (Imu and AccelStamped alike)."""
    linear = msg.linear_acceleration if isinstance(msg, Imu) else msg.accel.linear
    return getattr(linear, axis)


def topic_input_from(settings: dict, origin_ns: int) -> TopicInput:
    """A TopicInput (gate limits, delay, stale rule) from the node's ``input.*`` settings."""
    s = settings
    gate = SampleGate(max_abs_accel_m_s2=s['input.max_abs_accel_m_s2'],
                      max_future_s=max(s['input.max_future_s'], 1e-9),
                      expected_frame_id=s['input.frame_id'], max_rate_hz=s['input.max_rate_hz'])
    return TopicInput(origin_ns, gate, delay_s=s['input.delay_s'],
                      stale_timeout_s=s['input.timeout_s'], stale_policy=s['input.stale_policy'])


def sensor_qos(depth: int) -> QoSProfile:
    """ROS's sensor-data profile (best effort, volatile) with a deeper history."""
    profile = QoSProfile(depth=depth)
    profile.reliability = qos_profile_sensor_data.reliability
    profile.durability = qos_profile_sensor_data.durability
    return profile


class TopicSeatSubscriber:
    """Subscribes (sensor-data QoS) and offers every sample to a TopicInput by its stamp."""

    def __init__(self, node: Node, settings: dict, topic_input: TopicInput, lock,
                 on_reject) -> None:
        self.node = node
        self.lock = lock  # the node's: the stepping thread reads the same TopicInput
        self.settings = settings
        self.input = topic_input
        self.on_reject = on_reject
        self.subscription = node.create_subscription(
            MESSAGE_TYPES[settings['input.type']], settings['input.topic'], self._receive,
            sensor_qos(settings['input.qos_depth']))

    def _receive(self, msg) -> None:
        with self.lock:
            self._offer(msg)

    def _offer(self, msg) -> None:
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        accel = vertical_reading(msg, self.settings['input.axis'])
        if self.settings['input.remove_gravity']:
            accel -= self.settings['input.gravity_m_s2']
        now_ns = self.node.get_clock().now().nanoseconds
        rejection = self.input.offer(stamp_ns, accel, msg.header.frame_id, now_ns)
        if rejection is not None:
            self.on_reject(rejection, stamp_ns, accel, msg.header.frame_id)
