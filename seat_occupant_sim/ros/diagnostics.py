"""The node's health as diagnostic_msgs: what a person needs to trust the outputs."""

from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
HARDWARE_ID = 'seat_occupant_model'


class TickStats:
    """Timer periods and tick compute times since the last report."""

    def __init__(self, history: int = 20000) -> None:
        self.periods = deque(maxlen=history)
        self.compute = deque(maxlen=history)
        self.last_start: float | None = None
        self.overruns = 0
        self.total_overruns = 0
        self.ticks = 0

    def tick(self, start: float, end: float, nominal_period: float) -> None:
        """Record one tick that ran from ``start`` to ``end`` (monotonic seconds)."""
        if self.last_start is not None:
            self.periods.append(start - self.last_start)
        self.last_start = start
        self.compute.append(end - start)
        self.ticks += 1
        if end - start > nominal_period:
            self.overruns += 1
            self.total_overruns += 1

    def report(self, nominal_period: float, elapsed: float) -> list[KeyValue]:
        """Figures for the window since the last report; starts a new window."""
        periods = np.fromiter(self.periods, float) if self.periods else np.zeros(1)
        compute = np.fromiter(self.compute, float) if self.compute else np.zeros(1)
        error = np.abs(periods - nominal_period) * 1e3
        values = [
            ('achieved_rate_hz', self.ticks / elapsed if elapsed > 0 else 0.0),
            ('nominal_rate_hz', 1.0 / nominal_period),
            ('period_error_p50_ms', np.percentile(error, 50)),
            ('period_error_p99_ms', np.percentile(error, 99)),
            ('period_error_max_ms', error.max()),
            ('tick_time_mean_us', compute.mean() * 1e6),
            ('tick_time_p99_us', np.percentile(compute, 99) * 1e6),
            ('tick_time_max_us', compute.max() * 1e6),
            ('overruns_in_window', self.overruns),
            ('overruns_total', self.total_overruns),
        ]
        self.periods.clear()
        self.compute.clear()
        self.ticks = 0
        self.overruns = 0
        return key_values(values)


def key_values(pairs) -> list[KeyValue]:
    """KeyValue list from (key, value) pairs; floats with 4 significant digits."""
    return [KeyValue(key=k, value=f'{v:.4g}' if isinstance(v, float) else str(v))
            for k, v in pairs]


def status(name: str, level: int, message: str, values: list[KeyValue],
           hardware_id: str = HARDWARE_ID) -> DiagnosticStatus:
    """One DiagnosticStatus."""
    return DiagnosticStatus(level=level, name=name, message=message,
                            hardware_id=hardware_id, values=values)


class NodeStatus:
    """Statuses of one node, named ``<fully qualified node name>: <part>``.

    With one occupant_node per seat (each in its own namespace) a monitor tells the seats
    apart by name, and by hardware_id, which names the node's seat as well.
    """

    def __init__(self, node) -> None:
        self.node_name = node.get_fully_qualified_name()
        self.hardware_id = f'{HARDWARE_ID}:{self.node_name}'

    def __call__(self, part: str, level: int, message: str,
                 values: list[KeyValue]) -> DiagnosticStatus:
        return status(f'{self.node_name}: {part}', level, message, values, self.hardware_id)
