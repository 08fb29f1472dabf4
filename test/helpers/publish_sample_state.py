"""Publish sample_state() on the topic given as argv[1] at 20 Hz until killed."""

import sys

import rclpy
from rclpy.executors import SingleThreadedExecutor

from helpers.sample_messages import sample_state
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_sim.ros.stop_signals import StopRequest


def main() -> None:
    """Publish until SIGTERM/SIGINT."""
    stop = StopRequest(None)
    node = rclpy.create_node('sample_state_publisher')
    publisher = node.create_publisher(OccupantState, sys.argv[1], 10)
    message = sample_state()
    node.create_timer(0.05, lambda: publisher.publish(message))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stop.spin(executor, node.context)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
