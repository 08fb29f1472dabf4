"""What paces the stepping tick: a thread of its own on wall time, a ROS timer on sim time.

At 1 kHz, rclpy's executor costs more than the tick: each timer callback rebuilds its
wait set in Python (measured here: the node used 70 % of a core at 1 kHz with the tick
on a timer). A thread that sleeps to absolute deadlines costs one wake-up per tick and
leaves the executor to services, parameters and subscriptions. Under
use_sim_time the clock is /clock from a replayed log, which only a ROS timer follows.

Either way the tick runs under the node's lock, which every other callback takes too,
so the model is never read half-stepped.
"""

import threading
import time
from collections.abc import Callable


class SteppingThread:
    """Calls ``tick`` every ``period_s`` of monotonic time on a daemon thread.

    Deadlines are absolute (no drift). After a stall longer than a period the next
    deadline restarts from now instead of firing the missed ticks back to back: the
    tick itself catches model time up from the clock.
    """

    def __init__(self, period_s: float, tick: Callable[[], None], lock) -> None:
        self.period_s = period_s
        self._tick = tick
        self._lock = lock
        self._running = True
        self._thread = threading.Thread(target=self._run, name='occupant_stepping',
                                        daemon=True)
        self._thread.start()

    def _run(self) -> None:
        deadline = time.monotonic()
        while self._running:
            deadline += self.period_s
            delay = deadline - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            if time.monotonic() - deadline > 0.5 * self.period_s:
                deadline = time.monotonic()
            with self._lock:
                if not self._running:
                    return
                self._tick()

    @staticmethod
    def now_ns() -> int:
        """ROS time without use_sim_time is the system clock; read directly, it costs a
        twentieth of rclpy's Clock.now()."""
        return time.time_ns()

    def set_period(self, period_s: float) -> None:
        """Takes effect from the next deadline."""
        self.period_s = period_s

    def stop(self, wait: bool = True) -> None:
        """No tick starts after this; with ``wait``, return once the thread has ended
        (not from a callback that holds the lock: the thread may be waiting for it)."""
        self._running = False
        if wait:
            self._thread.join(timeout=5.0)


class TimerPacer:
    """The same interface over a ROS timer on the node's clock (follows /clock)."""

    def __init__(self, node, period_s: float, tick: Callable[[], None], lock) -> None:
        self._node = node
        self._tick = tick
        self._lock = lock
        self._timer = node.create_timer(period_s, self._locked_tick)

    def _locked_tick(self) -> None:
        with self._lock:
            self._tick()

    def now_ns(self) -> int:
        """The node's ROS time (from /clock under use_sim_time)."""
        return self._node.get_clock().now().nanoseconds

    def set_period(self, period_s: float) -> None:
        """Recreate the timer with the new period."""
        self._node.destroy_timer(self._timer)
        self._timer = self._node.create_timer(period_s, self._locked_tick)

    def stop(self, wait: bool = True) -> None:
        """The timer's callbacks run in the executor, so there is nothing to wait for."""
        self._node.destroy_timer(self._timer)


def start_pacer(node, period_s: float, tick: Callable[[], None], lock):
    """A SteppingThread on wall time, a TimerPacer under use_sim_time."""
    if node.get_parameter('use_sim_time').value:
        return TimerPacer(node, period_s, tick, lock)
    return SteppingThread(period_s, tick, lock)
