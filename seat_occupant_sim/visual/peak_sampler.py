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
             body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rows, peak ARs through each row): the rows of the block that start a period and
        the running peak ARs (rows, bodies) through them. ``t_ns`` are the state instants
        (int ns), ``seat`` (k,) and ``body`` (k, 6) m/s^2."""
        t_ns = np.asarray(t_ns, dtype=np.int64)
        if not len(t_ns):
            return np.empty(0, dtype=np.int64), np.empty((0, self.ratios.body_count))
        if self.origin is None:
            self.origin = int(t_ns[0])
        rows = self.cadence.starts(t_ns)
        bounds = np.concatenate(([0], rows + 1))          # a tick through each reading's row
        if bounds[-1] < len(t_ns):
            bounds = np.append(bounds, len(t_ns))          # and the rest of the block
        ends = (t_ns[bounds[1:] - 1] - self.origin) * 1e-9
        peaks = self.ratios.update_ticks(ends, bounds, seat, body).peak
        return rows, peaks[:len(rows)]
