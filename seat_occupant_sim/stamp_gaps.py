"""Gaps in a stream of sample stamps, by one rule for a log and a live topic.

A sample stream has a period of its own (the median of its first intervals); an interval of
more than contract.GAP_PERIODS periods between a stamp and the newest before it is a gap,
and the periods it spans are samples that never came: the sensor paused, or they were lost
on the way (a log's recorder, a node's input queue that overflowed while it was held up,
which DDS does not report as lost). The log reader lists them among a log's problems, the
live node on /diagnostics; the counts are the same for the same stamps.
"""

from __future__ import annotations

import numpy as np

from seat_occupant_sim import contract


class StampGaps:
    """Counts gaps in stamps offered in blocks (in arrival order, each block increasing)."""

    def __init__(self) -> None:
        self.nominal_period_ns: float | None = None
        self.newest_ns: int | None = None
        self.count = 0
        self.missing = 0                 # samples the gaps span
        self.largest_s = 0.0
        self.last_gap_ns: int | None = None     # the stamp after the newest gap
        self._intervals: list[int] = []

    @property
    def nominal_period_s(self) -> float | None:
        """The stream's own sample period, once GAP_NOMINAL_INTERVALS intervals came."""
        return None if self.nominal_period_ns is None else self.nominal_period_ns * 1e-9

    def recent(self) -> bool:
        """Whether the newest gap ended within contract.GAP_WARN_S of the newest stamp."""
        return (self.last_gap_ns is not None and self.newest_ns is not None
                and self.newest_ns - self.last_gap_ns <= contract.GAP_WARN_S * 1e9)

    def describe(self) -> str:
        """One sentence: how many gaps, the samples they span, the largest."""
        return (f'{self.count} gap(s) in the stamps longer than {contract.GAP_PERIODS:g} '
                f'sample periods, {self.missing} sample(s) missing, the largest '
                f'{self.largest_s:.3g} s')

    def restart(self) -> None:
        """The next stamp has no interval before it (the input started over); counts stay."""
        self.newest_ns = None

    def update(self, t_ns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(gap mask, interval in ns) of each stamp of the block, against the newest before
        it (a repeated or backwards stamp is no gap); the counts updated."""
        t_ns = np.asarray(t_ns, dtype=np.int64)
        if not t_ns.size:
            return np.zeros(0, dtype=bool), np.zeros(0, dtype=np.int64)
        first = int(t_ns[0]) if self.newest_ns is None else self.newest_ns
        previous = np.maximum.accumulate(np.concatenate(([first], t_ns[:-1])))
        intervals = t_ns - previous
        self.newest_ns = max(first, int(t_ns.max()))
        if self.nominal_period_ns is None:
            self._intervals += intervals[intervals > 0][:contract.GAP_NOMINAL_INTERVALS].tolist()
            if len(self._intervals) < contract.GAP_NOMINAL_INTERVALS:
                return np.zeros(t_ns.size, dtype=bool), intervals
            self.nominal_period_ns = float(np.median(self._intervals))
        gap = intervals > contract.GAP_PERIODS * self.nominal_period_ns
        if gap.any():
            spans = intervals[gap]
            self.count += int(spans.size)
            self.missing += int(np.sum(np.rint(spans / self.nominal_period_ns) - 1))
            self.largest_s = max(self.largest_s, float(spans.max()) * 1e-9)
            self.last_gap_ns = int(t_ns[np.flatnonzero(gap)[-1]])
        return gap, intervals
