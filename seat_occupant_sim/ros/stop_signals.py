"""SIGINT and SIGTERM as a request to stop that the process's main loop sees, not rclpy.

rclpy's own handler shuts the context down from its signal thread while the executor may be
taking a message or building its wait set; the spin then raised RCLError or RuntimeError, not
ExternalShutdownException, and a node stopped by a signal exited with 1 (seen in CI, twice in
one run). Here the handler only records the signal: the loop ends after its current
spin_once, and the process stops its parts in order with the graph still up.
"""

from __future__ import annotations

import signal

import rclpy
from rclpy.signals import SignalHandlerOptions

SPIN_TIMEOUT_S = 0.1                # how late the loop may see a stop request


class StopRequest:
    """rclpy started without its signal handlers; SIGINT and SIGTERM recorded here."""

    def __init__(self, args: list[str] | None) -> None:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        self.signals: list[int] = []
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, lambda signum, frame: self.signals.append(signum))

    def __bool__(self) -> bool:
        return bool(self.signals)

    def spin(self, executor, context) -> None:
        """Spin until a stop is requested or the context is shut down."""
        while not self and rclpy.ok(context=context):
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
