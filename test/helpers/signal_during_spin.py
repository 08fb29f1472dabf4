"""Spin a node that publishes to itself every 0.5 ms; SIGTERM it at a random moment.

Stopped through the product's StopRequest, as the node and the recorder are. Exit status 0
only if the spin and the stop raised nothing (a broken one is printed): one process a round,
since rclpy's signal handling is set up once per process.
"""

import os
import random
import signal
import threading
import traceback

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

from seat_occupant_sim.ros.stop_signals import StopRequest


def one_round() -> None:
    stop = StopRequest(None)
    node = rclpy.create_node('signal_during_spin')
    try:
        publisher = node.create_publisher(Float64, 'signal_during_spin', 100)
        received = []
        node.create_subscription(Float64, 'signal_during_spin', received.append, 100)
        node.create_timer(0.0005, lambda: publisher.publish(Float64(data=1.0)))
        threading.Timer(random.uniform(0.1, 0.3),
                        lambda: os.kill(os.getpid(), signal.SIGTERM)).start()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        stop.spin(executor, node.context)
        if not received:
            raise RuntimeError('no message went round before the signal')
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def main() -> int:
    try:
        one_round()
    except Exception:               # a spin that the signal broke: what the test looks for
        traceback.print_exc()
        return 1
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
