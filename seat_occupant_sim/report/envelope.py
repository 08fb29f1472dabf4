"""Min/max envelope of long signals in bounded memory, for plots that stay small.

Samples fall into time bins of equal width; when there are more than twice ``target`` bins
the width doubles and neighbouring bins merge. An hour at 1 kHz becomes a few thousand
(min, max) pairs per channel, and every peak stays visible at any zoom.
"""

from __future__ import annotations

import numpy as np


class Envelope:
    """Streaming per-bin min and max of ``channels`` signals against int-ns time."""

    def __init__(self, channels: int, target: int = 4000, first_width_ns: int = 1_000_000):
        self.channels = channels
        self.target = target
        self.width = int(first_width_ns)
        self.origin: int | None = None
        self.index = np.empty(0, np.int64)
        self.low = np.empty((0, channels))
        self.high = np.empty((0, channels))

    def add(self, t_ns: np.ndarray, values: np.ndarray) -> None:
        """A block of samples: ``t_ns`` (k,) non-decreasing, ``values`` (k, channels)."""
        if not len(t_ns):
            return
        if self.origin is None:
            self.origin = int(t_ns[0])
        values = np.asarray(values, float).reshape(len(t_ns), self.channels)
        index = (np.asarray(t_ns, np.int64) - self.origin) // self.width
        self._append(*_reduce(index, values, values))
        while len(self.index) > 2 * self.target:
            self.width *= 2
            self.index, self.low, self.high = _reduce(self.index // 2, self.low, self.high)

    def _append(self, index, low, high) -> None:
        if len(self.index) and index[0] == self.index[-1]:
            self.low[-1] = np.minimum(self.low[-1], low[0])
            self.high[-1] = np.maximum(self.high[-1], high[0])
            index, low, high = index[1:], low[1:], high[1:]
        self.index = np.concatenate((self.index, index))
        self.low = np.concatenate((self.low, low))
        self.high = np.concatenate((self.high, high))

    def times_s(self) -> np.ndarray:
        """Bin centres, s after the first sample."""
        return (self.index + 0.5) * self.width * 1e-9


def _reduce(index, low, high):
    """Rows with equal (sorted) index folded into one: their min of ``low``, max of ``high``."""
    starts = np.flatnonzero(np.concatenate(([True], index[1:] != index[:-1])))
    return (index[starts], np.minimum.reduceat(low, starts, axis=0),
            np.maximum.reduceat(high, starts, axis=0))
