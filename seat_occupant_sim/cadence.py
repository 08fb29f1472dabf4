"""The output cadence, one rule for the live node and the offline engine.

An output at rate r is due whenever the driver's clock (the node's tick clock; a replay's
state stamps) enters a new period of contract.period_ns(r) counted from its first reading:
the first message one period after the start, then one per period on that fixed grid. A
reading that skips periods gives one message, not a burst (missed periods are not made
up); a clock that goes back (a replayed log restarted its /clock) starts a new grid there.
``due`` asks for one reading (the node, per tick), ``starts`` for an array of them (the
engine, per block); a test holds them to the same answers.
"""

from __future__ import annotations

import numpy as np


class Cadence:
    """Which clock readings start a new output period (see the module docstring)."""

    def __init__(self, period_ns: int) -> None:
        if int(period_ns) <= 0:
            raise ValueError(f'period_ns must be positive, got {period_ns!r}')
        self.period_ns = int(period_ns)
        self.origin: int | None = None
        self.group = 0

    def due(self, now_ns: int) -> bool:
        """Whether an output is due at this reading."""
        now_ns = int(now_ns)
        if self.origin is None or now_ns < self.origin + self.group * self.period_ns:
            self.origin, self.group = now_ns, 0            # first reading, or the clock went back
            return False
        group = (now_ns - self.origin) // self.period_ns
        if group == self.group:
            return False
        self.group = group
        return True

    def starts(self, t_ns: np.ndarray) -> np.ndarray:
        """Indices of the readings ``t_ns`` at which an output is due (as ``due`` on each)."""
        t_ns = np.asarray(t_ns, dtype=np.int64)
        edges = [0, *(np.flatnonzero(np.diff(t_ns) < 0) + 1).tolist(), t_ns.size]
        found = [lo + self._rising(t_ns[lo:hi]) for lo, hi in zip(edges, edges[1:]) if hi > lo]
        return np.concatenate(found) if found else np.empty(0, dtype=np.int64)

    def _rising(self, t_ns: np.ndarray) -> np.ndarray:
        """starts() of non-decreasing readings: only the first can send the clock back."""
        if self.origin is None or int(t_ns[0]) < self.origin + self.group * self.period_ns:
            self.origin, self.group = int(t_ns[0]), 0
        group = (t_ns - self.origin) // self.period_ns
        previous = np.concatenate(([self.group], group[:-1]))
        self.group = int(group[-1])
        return np.flatnonzero(group != previous)
