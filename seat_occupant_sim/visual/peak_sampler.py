"""The running peak ARs sampled at a fixed rate along a replayed drive.

Offline outputs (the replay's markers, the drive report) show the running peak AR as the node
does: a RunningRatios fed with every sample, read at the output's rate.
"""

from __future__ import annotations

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.cadence import Cadence
from seat_occupant_sim.model.running_ratios import RunningRatios


class PeakSampler:
    """Feeds a RunningRatios with blocks of samples; says at which rows a reading is due (the
    node's output cadence, seat_occupant_sim.cadence)."""

    def __init__(self, window_s: float, rate_hz: float) -> None:
        if not rate_hz > 0:
            raise ValueError(f'rate_hz must be positive, got {rate_hz!r}')
        self.ratios = RunningRatios(window_s)
        self.cadence = Cadence(contract.period_ns(rate_hz))
        self.origin: int | None = None

    def take(self, t_ns: np.ndarray, seat: np.ndarray,
             body: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """(row, peak ARs through that row) for each row of the block that starts a period.
        ``t_ns`` are the state instants (int ns), ``seat`` (k,) and ``body`` (k, 6) m/s^2."""
        if not len(t_ns):
            return []
        if self.origin is None:
            self.origin = int(t_ns[0])
        readings, lo = [], 0
        for row in self.cadence.starts(t_ns).tolist():
            self._update(t_ns, seat, body, lo, row + 1)
            readings.append((row, self.ratios.peak().copy()))
            lo = row + 1
        self._update(t_ns, seat, body, lo, len(t_ns))
        return readings

    def _update(self, t_ns, seat, body, lo: int, hi: int) -> None:
        if hi > lo:
            self.ratios.update((int(t_ns[hi - 1]) - self.origin) * 1e-9, seat[lo:hi],
                               body[lo:hi])
