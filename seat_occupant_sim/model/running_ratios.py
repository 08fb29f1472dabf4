"""Running acceleration ratios (peak and RMS of each body over the seat) on a sliding window.

The window is measured in model time and covers whole ticks: every update() stores one
block per tick (its end time, its sample count, and per channel the maximum of |a| and the
sum of a^2), and the window holds the ticks whose end lies within window_s of the newest
tick's end (always at least the newest one). update() is O(n) for a tick of n substeps
and runs compiled (the node calls it at up to 1 kHz, where numpy's per-call cost was a
third of the tick): ratio_kernels.py, built ahead of time when aot.py's module is current.
A query is O(ticks in the window) and cached until the next update.

Changing the window at run time: a shorter window applies at once; a longer one can only
cover the history that was kept (the old window), so it fills up as new ticks arrive
(sample_count shows how much it covers). A tick ending earlier than the previous one (the
model was reset) starts the history afresh. A ratio whose seat figure is zero (no
data, or the seat at rest) is NaN: it is undefined, not 0 or 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from seat_occupant_sim.model import aot

from seat_occupant_sim import contract


@dataclass(frozen=True)
class TickFigures:
    """The window's figures after each of several ticks (RunningRatios.update_ticks): row i
    what peak(), rms(), seat_peak, seat_rms and sample_count give after tick i."""

    peak: np.ndarray            # (ticks, bodies) peak ratios
    rms: np.ndarray             # (ticks, bodies) RMS ratios
    seat_peak: np.ndarray       # (ticks,) m/s^2
    seat_rms: np.ndarray        # (ticks,) m/s^2
    sample_count: np.ndarray    # (ticks,) substeps in the window

    @classmethod
    def of(cls, peak: np.ndarray, rms: np.ndarray, count: np.ndarray) -> TickFigures:
        """From the window's peak and RMS per channel (channel 0: the seat) after each
        tick."""
        return cls(_ratios(peak), _ratios(rms), peak[:, 0].copy(), rms[:, 0].copy(),
                   np.asarray(count, dtype=np.int64))


def _ratios(figures: np.ndarray) -> np.ndarray:
    """Each row's bodies over its seat (channel 0); NaN where the seat figure is not > 0."""
    seat = figures[:, :1]
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.where(seat > 0.0, figures[:, 1:] / seat, np.nan)


class RunningRatios:
    """Sliding-window peak and RMS ratios of body_count bodies to the seat."""

    definition = contract.RATIOS_DEFINITION

    def __init__(self, window_s: float, body_count: int = 6):
        if int(body_count) < 1:
            raise ValueError(f'body_count must be >= 1, got {body_count!r}')
        self.body_count = int(body_count)
        self._push_tick = aot.kernel('push_tick')
        self._push_ticks = aot.kernel('push_ticks')
        self._first_in_window = aot.kernel('first_in_window')
        self._capacity = 64
        self._allocate(self._capacity)
        self.reset()
        self.set_window(window_s)

    def _allocate(self, capacity: int) -> None:
        channels = self.body_count + 1
        self._t_end = np.empty(2 * capacity)
        self._n = np.empty(2 * capacity, dtype=np.int64)
        self._peak = np.empty((2 * capacity, channels))
        self._sumsq = np.empty((2 * capacity, channels))

    def reset(self) -> None:
        """Forget all history."""
        self._lo = 0
        self._hi = 0
        self._cache: tuple[np.ndarray, np.ndarray, int] | None = None

    @property
    def window_s(self) -> float:
        """Window length, s of model time."""
        return self._window_s

    def set_window(self, window_s: float) -> None:
        """Change the window (see the module docstring for what happens to history)."""
        if not (math.isfinite(window_s) and window_s > 0.0):
            raise ValueError(f'window_s must be finite and > 0, got {window_s!r}')
        self._window_s = float(window_s)
        self._prune()
        self._cache = None

    def update(self, t_end: float, seat_acc: np.ndarray, body_acc: np.ndarray) -> None:
        """Add one tick: seat acceleration (n,) and body absolute acceleration (n, bodies)."""
        seat = np.asarray(seat_acc, dtype=np.float64).reshape(-1)
        body = np.asarray(body_acc, dtype=np.float64)
        if body.shape != (seat.size, self.body_count) or seat.size == 0:
            raise ValueError(f'expected seat_acc (n,) and body_acc (n, {self.body_count}) '
                             f'with n >= 1, got {seat.shape} and {body.shape}')
        if self._hi > self._lo and t_end < self._t_end[self._hi - 1]:
            self.reset()
        self._make_room()
        self._lo = self._push_tick(self._t_end, self._n, self._peak, self._sumsq, self._lo,
                                   self._hi, float(t_end), seat, body, self._window_s)
        self._hi += 1
        self._cache = None

    def update_ticks(self, t_ends: np.ndarray, bounds: np.ndarray, seat_acc: np.ndarray,
                     body_acc: np.ndarray) -> TickFigures:
        """Several ticks at once, tick i the samples bounds[i]:bounds[i + 1] ending at
        t_ends[i]; row i of each figure is what peak(), rms(), seat_peak, seat_rms and
        sample_count give after tick i.

        The same as update() and the figures tick by tick, to the bit, in one compiled call:
        an offline drive read at 10 Hz spent more in those Python calls than in the ticks'
        samples.
        """
        seat = np.asarray(seat_acc, dtype=np.float64).reshape(-1)
        body = np.asarray(body_acc, dtype=np.float64)
        t_ends = np.ascontiguousarray(t_ends, dtype=np.float64)
        bounds = np.ascontiguousarray(bounds, dtype=np.int64)
        if (body.shape != (seat.size, self.body_count) or bounds.shape != (t_ends.size + 1,)
                or (t_ends.size and (bounds[0] < 0 or bounds[-1] > seat.size
                                     or not (np.diff(bounds) > 0).all()))):
            raise ValueError(f'expected seat_acc (n,), body_acc (n, {self.body_count}) and '
                             'increasing bounds within n, one more than t_ends')
        count = t_ends.size
        previous = self._t_end[self._hi - 1] if self._hi > self._lo else -np.inf
        if count and (t_ends[0] < previous or (np.diff(t_ends) < 0).any()):
            ticks = []                                 # a reset inside: tick by tick
            for i in range(count):
                self.update(t_ends[i], seat[bounds[i]:bounds[i + 1]],
                            body[bounds[i]:bounds[i + 1]])
                ticks.append(self._figures())
            return TickFigures.of(*(np.array(column) for column in zip(*ticks)))
        self._make_room(count)
        channels = self.body_count + 1
        peak, sumsq = np.empty((count, channels)), np.empty((count, channels))
        n = np.empty(count, dtype=np.int64)
        self._lo = self._push_ticks(self._t_end, self._n, self._peak, self._sumsq, self._lo,
                                    self._hi, t_ends, bounds, seat, body, self._window_s,
                                    peak, sumsq, n)
        self._hi += count
        self._cache = None
        return TickFigures.of(peak, np.sqrt(sumsq / n[:, None]), n)

    def _make_room(self, count: int = 1) -> None:
        """Room for ``count`` more ticks: compact the live rows to the front or grow the
        buffers."""
        if self._hi + count <= len(self._t_end):
            return
        live = slice(self._lo, self._hi)
        arrays = (self._t_end[live].copy(), self._n[live].copy(),
                  self._peak[live].copy(), self._sumsq[live].copy())
        count_live = self._hi - self._lo
        if count_live + count > self._capacity:
            while count_live + count > self._capacity:
                self._capacity *= 2
            self._allocate(self._capacity)
        for target, source in zip((self._t_end, self._n, self._peak, self._sumsq), arrays):
            target[:count_live] = source
        self._lo, self._hi = 0, count_live

    def _prune(self) -> None:
        """Drop ticks that ended window_s or more before the newest tick's end."""
        if self._hi > self._lo:
            self._lo = self._first_in_window(self._t_end, self._lo, self._hi, self._window_s)

    def _figures(self) -> tuple[np.ndarray, np.ndarray, int]:
        """(peak per channel, rms per channel, samples) over the window; channel 0 = seat."""
        if self._cache is None:
            live = slice(self._lo, self._hi)
            count = int(self._n[live].sum())
            if count == 0:
                nan = np.full(self.body_count + 1, np.nan)
                self._cache = (nan, nan, 0)
            else:
                self._cache = (self._peak[live].max(axis=0),
                               np.sqrt(self._sumsq[live].sum(axis=0) / count), count)
        return self._cache

    def peak(self) -> np.ndarray:
        """max|a_body| / max|a_seat| over the window, per body (the paper's AR)."""
        return _ratios(self._figures()[0][None])[0]

    def rms(self) -> np.ndarray:
        """rms(a_body) / rms(a_seat) over the window, per body."""
        return _ratios(self._figures()[1][None])[0]

    @property
    def seat_peak(self) -> float:
        """max|a_seat| over the window, m/s^2 (NaN if empty)."""
        return float(self._figures()[0][0])

    @property
    def seat_rms(self) -> float:
        """rms(a_seat) over the window, m/s^2 (NaN if empty)."""
        return float(self._figures()[1][0])

    @property
    def sample_count(self) -> int:
        """Model substeps inside the window."""
        return self._figures()[2]
