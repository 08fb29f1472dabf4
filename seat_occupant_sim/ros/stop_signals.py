"""SIGINT and SIGTERM as a request to stop that the process's main loop sees, not rclpy.

rclpy's own handler shuts the context down from its signal thread while the executor may be
taking a message or building its wait set; the spin then raised RCLError or RuntimeError, not
ExternalShutdownException, and a node stopped by a signal exited with 1 (seen in CI, twice in
one run). Here the handler only records the signal and completes a future: the spin ends, and
the process stops its parts in order with the graph still up.

Python runs signal handlers on the main thread only, and not while it is blocked in the
middleware's wait, so rclpy's executors spin on a thread of their own until that future is
done, while the main thread waits for them (a wait that signals interrupt). Polling with
``spin_once(timeout_sec)`` instead cost a new timer in every wait: behind a 200 Hz /clock on
a loaded machine the node's sim-time ticks fell behind it (docs/performance.md). The
EventsExecutor (the recorder) is not woken by a future, and its spin_once with a timeout is
cheap: it is polled on the main thread. The player spins nothing: it publishes from its main
loop, which sleeps through ``sleep`` and ends when a stop was requested.
"""

from __future__ import annotations

import signal
import threading
import time

import rclpy
from rclpy.executors import Executor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

POLL_S = 0.1                # the EventsExecutor and sleep(): how late a stop request may be seen


class StopRequest:
    """rclpy started without its signal handlers; SIGINT and SIGTERM recorded here."""

    def __init__(self, args: list[str] | None) -> None:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        self.signals: list[int] = []
        self._requested = Future()
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, self._request)

    def __bool__(self) -> bool:
        return bool(self.signals)

    def _request(self, signum: int, frame) -> None:
        self.signals.append(signum)
        if not self._requested.done():
            self._requested.set_result(signum)

    def sleep(self, seconds: float) -> None:
        """Sleep, but no longer than POLL_S after a stop was requested: for a main loop
        that paces itself (the player) instead of spinning."""
        end = time.monotonic() + seconds
        while not self and (left := end - time.monotonic()) > 0:
            time.sleep(min(left, POLL_S))

    def spin(self, executor, context) -> None:
        """Spin until a stop is requested or the context is shut down; from the main thread.
        An exception of a callback is raised here, as from ``executor.spin()``."""
        if not isinstance(executor, Executor):     # the EventsExecutor
            while not self and rclpy.ok(context=context):
                executor.spin_once(timeout_sec=POLL_S)
            return
        failure: list[BaseException] = []

        def run() -> None:
            try:
                executor.spin_until_future_complete(self._requested)
            except BaseException as error:         # raised on the main thread below
                failure.append(error)
        spinner = threading.Thread(target=run, name='executor', daemon=True)
        spinner.start()
        spinner.join()
        if failure:
            raise failure[0]
