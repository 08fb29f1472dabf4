"""The node's slower outputs (ratios, comfort, diagnostics, log), run by the stepping loop.

Run on the same thread as the tick, right after it, they fill the slack of the period
instead of waking the executor: on a ROS timer each one held the node's lock while the
stepping thread waited, and those waits were the largest period errors at high rates.
Times are the tick's clock (wall, or /clock under use_sim_time). No ROS import: the cadence (seat_occupant_sim.cadence, shared with the offline engine) is
tested alone.
"""

from collections.abc import Callable
from typing import NamedTuple

from seat_occupant_sim.cadence import Cadence

NS = 1_000_000_000


def always() -> bool:
    return True


def never() -> bool:
    return False


class Due(NamedTuple):
    """An output due: its callback, and whether it reports the model at the tick it is due at
    (then that tick must have stepped; housekeeping such as a filter flush need not wait)."""

    callback: Callable[[], None]
    reads_model: bool


class OutputSchedule:
    """Named callbacks, each on its own Cadence; ``due`` says which have come due."""

    def __init__(self) -> None:
        self._entries: dict[str, tuple[Cadence, Callable[[], None], Callable[[], bool]]] = {}

    def set(self, name: str, period_ns: int, callback: Callable[[], None],
            reads_model: Callable[[], bool] = always) -> None:
        """Add or re-time an output; a period <= 0 removes it. First due one period on.
        ``reads_model`` says, when it is due, whether the callback reports the model (e.g.
        not while nobody listens to what it would publish)."""
        if period_ns <= 0:
            self._entries.pop(name, None)
            return
        self._entries[name] = (Cadence(period_ns), callback, reads_model)

    def names(self) -> list[str]:
        return sorted(self._entries)

    def due(self, now_ns: int) -> list[Due]:
        """The outputs due at this reading, for the caller to run once the tick they report
        on has stepped (each at most once: missed periods are not made up)."""
        return [Due(callback, reads_model()) for cadence, callback, reads_model
                in self._entries.values() if cadence.due(now_ns)]
