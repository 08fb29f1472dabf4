"""Publish seat motion as sensor_msgs/Imu from the test process, stamped with the clock."""

import math

from sensor_msgs.msg import Imu

G = 9.80665


class ImuSinusoid:
    """Imu z = g + amplitude_g*g*sin(2*pi*f*t) (gravity included, REP 145) at ``rate_hz``."""

    def __init__(self, probe, topic: str = 'seat/imu', frequency_hz: float = 5.0,
                 amplitude_g: float = 1.0, rate_hz: float = 500.0, frame_id: str = 'seat'):
        self.probe = probe
        self.frequency_hz = frequency_hz
        self.amplitude = amplitude_g * G
        self.publisher = probe.node.create_publisher(Imu, topic, 100)
        self.frame_id = frame_id
        self.t0_ns = None
        self.sent = 0
        self.last_stamp_ns: int | None = None
        self.paused = False
        self.timer = probe.node.create_timer(1.0 / rate_hz, self.publish_now)

    def publish_now(self) -> None:
        """One sample stamped now."""
        if self.paused:
            return
        now_ns = self.probe.node.get_clock().now().nanoseconds
        self.t0_ns = self.t0_ns or now_ns
        t = (now_ns - self.t0_ns) * 1e-9
        self.publish(now_ns, G + self.amplitude * math.sin(2 * math.pi * self.frequency_hz * t))

    def publish(self, stamp_ns: int, z: float, frame_id: str | None = None) -> None:
        """One Imu sample with the given stamp and z reading."""
        msg = Imu()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        msg.header.frame_id = self.frame_id if frame_id is None else frame_id
        msg.linear_acceleration.z = z
        self.publisher.publish(msg)
        self.sent += 1
        self.last_stamp_ns = stamp_ns
