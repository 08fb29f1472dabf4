"""Publish sample_state() on the topic given as argv[1] at 20 Hz until killed."""

import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from helpers.sample_messages import sample_state
from seat_occupant_msgs.msg import OccupantState


def main() -> None:
    """Publish until SIGTERM/SIGINT."""
    rclpy.init()
    signal.signal(signal.SIGTERM, lambda *_: rclpy.try_shutdown())
    node = rclpy.create_node('sample_state_publisher')
    publisher = node.create_publisher(OccupantState, sys.argv[1], 10)
    message = sample_state()
    node.create_timer(0.05, lambda: publisher.publish(message))
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
