"""Accepted seat-acceleration samples, turned into values on the model's substep grid.

Rule for a query time tau (seconds since ``origin_ns``), with S = stale_after_s:

- between two samples at most S apart: linear interpolation by stamp;
- after the newest sample, or inside a gap longer than S: the earlier sample is held
  for up to S, and beyond that the point is *stale*;
- before the oldest sample: the oldest is held for up to S, beyond that stale;
- a stale point is 0 (policy 'zero': the seat is at rest, so the occupant settles) or the
  held value (policy 'hold').

Only stamps decide, never arrival times, so the live node (which steps the model a fixed
input delay behind its clock) and the offline driver give the same seat acceleration
whenever every sample arrives within that delay. Each category is counted per call and in
total, for diagnostics. Storage is a bounded numpy buffer that stays contiguous (a double
length array compacted when full), so interpolation runs on views without copying.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from seat_occupant_sim.model import aot

STALE_POLICIES = ('zero', 'hold')


class PointCounts(NamedTuple):
    """How the points of a values_at call were obtained."""

    interpolated: int = 0
    held_before: int = 0
    held_after: int = 0
    held_in_gap: int = 0
    stale: int = 0


class SampleStream:
    """Bounded buffer of (stamp, acceleration) in strictly increasing stamp order.

    Args:
        capacity: most samples kept; when full the oldest is dropped (and counted).
        stale_after_s: S above (inf: never stale).
        stale_policy: 'zero' or 'hold'.
        origin_ns: stamp that is t = 0 s; times are float seconds since it, which keeps
            nanosecond resolution for ~100 days where epoch seconds would not.
    """

    def __init__(self, capacity: int = 16384, stale_after_s: float = math.inf,
                 stale_policy: str = 'zero', origin_ns: int = 0):
        if int(capacity) < 2:
            raise ValueError(f'capacity must be >= 2, got {capacity!r}')
        self.capacity = int(capacity)
        self.stale_after_s = stale_after_s
        self.stale_policy = stale_policy
        self.origin_ns = int(origin_ns)
        self._t = np.empty(2 * self.capacity)
        self._a = np.empty(2 * self.capacity)
        self.totals = dict.fromkeys(PointCounts._fields, 0)
        self.overflow_dropped = 0
        self._interp_grid = aot.kernel('interp_grid')
        self.clear()

    @property
    def stale_after_s(self) -> float:
        """Hold limit S in seconds (see the module docstring)."""
        return self._stale_after_s

    @stale_after_s.setter
    def stale_after_s(self, value: float) -> None:
        if not value > 0.0:
            raise ValueError(f'stale_after_s must be > 0, got {value!r}')
        self._stale_after_s = float(value)

    @property
    def stale_policy(self) -> str:
        """'zero' or 'hold'."""
        return self._stale_policy

    @stale_policy.setter
    def stale_policy(self, value: str) -> None:
        if value not in STALE_POLICIES:
            raise ValueError(f'stale_policy must be one of {STALE_POLICIES}, got {value!r}')
        self._stale_policy = value

    def clear(self) -> None:
        """Forget every sample (counters are kept)."""
        self._lo = 0
        self._hi = 0
        self.newest_stamp_ns: int | None = None
        self.last_counts = PointCounts()

    def __len__(self) -> int:
        return self._hi - self._lo

    def seconds(self, stamp_ns: int) -> float:
        """Stamp (ns) as seconds since origin_ns."""
        return (int(stamp_ns) - self.origin_ns) * 1e-9

    @property
    def times(self) -> np.ndarray:
        """Read-only view of the kept sample times (s since origin)."""
        view = self._t[self._lo:self._hi]
        view.flags.writeable = False
        return view

    @property
    def newest_time_s(self) -> float | None:
        """Time of the newest sample, None if empty."""
        return float(self._t[self._hi - 1]) if len(self) else None

    @property
    def oldest_time_s(self) -> float | None:
        """Time of the oldest kept sample, None if empty."""
        return float(self._t[self._lo]) if len(self) else None

    def age(self, t_s: float) -> float:
        """Seconds from the newest sample to t_s (inf if there is none)."""
        newest = self.newest_time_s
        return math.inf if newest is None else t_s - newest

    def is_stale(self, t_s: float) -> bool:
        """True if a value at t_s would be stale (no sample within stale_after_s before it)."""
        return self.age(t_s) > self._stale_after_s

    def _make_room(self, count: int) -> None:
        """Ensure count more samples fit after _hi, dropping the oldest beyond capacity."""
        excess = len(self) + count - self.capacity
        if excess > 0:
            drop = min(excess, len(self))
            self._lo += drop
            self.overflow_dropped += drop
        if self._hi + count > 2 * self.capacity:
            n = len(self)
            self._t[:n] = self._t[self._lo:self._hi]
            self._a[:n] = self._a[self._lo:self._hi]
            self._lo, self._hi = 0, n

    def append(self, stamp_ns: int, accel: float) -> None:
        """Add one sample; its stamp must be newer than the newest (gate the input first)."""
        stamp_ns = int(stamp_ns)
        if self.newest_stamp_ns is not None and stamp_ns <= self.newest_stamp_ns:
            raise ValueError(f'stamp {stamp_ns} ns is not after the newest {self.newest_stamp_ns}')
        self._make_room(1)
        self._t[self._hi] = self.seconds(stamp_ns)
        self._a[self._hi] = accel
        self._hi += 1
        self.newest_stamp_ns = stamp_ns

    def extend(self, stamps_ns: np.ndarray, accel: np.ndarray) -> None:
        """Add samples in strictly increasing stamp order, all newer than the newest."""
        stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
        accel = np.asarray(accel, dtype=np.float64)
        if stamps_ns.shape != accel.shape or stamps_ns.ndim != 1:
            raise ValueError('stamps_ns and accel must be 1-d arrays of one length')
        if stamps_ns.size == 0:
            return
        if np.any(np.diff(stamps_ns) <= 0) or (
                self.newest_stamp_ns is not None and int(stamps_ns[0]) <= self.newest_stamp_ns):
            raise ValueError('stamps must be strictly increasing and newer than the newest')
        stamps_ns, accel = stamps_ns[-self.capacity:], accel[-self.capacity:]
        count = stamps_ns.size
        self._make_room(count)
        self._t[self._hi:self._hi + count] = (stamps_ns - self.origin_ns) * 1e-9
        self._a[self._hi:self._hi + count] = accel
        self._hi += count
        self.newest_stamp_ns = int(stamps_ns[-1])

    def drop_before(self, t_s: float) -> None:
        """Forget samples not needed for times >= t_s (the last one at or before t_s stays)."""
        t = self._t[self._lo:self._hi]
        keep_from = int(np.searchsorted(t, t_s, side='right')) - 1
        if keep_from > 0:
            self._lo += keep_from

    def values_at(self, times_s: np.ndarray) -> np.ndarray:
        """Seat acceleration at each time by the rule of the module docstring."""
        times = np.asarray(times_s, dtype=np.float64)
        t = self._t[self._lo:self._hi]
        a = self._a[self._lo:self._hi]
        if t.size == 0:
            self._count(PointCounts(stale=times.size))
            return np.zeros_like(times)
        values = np.interp(times, t, a)
        limit = self._stale_after_s
        if times.size and self._all_interpolated(t, times):
            self._count(PointCounts(interpolated=times.size))
            return values
        idx = np.searchsorted(t, times, side='right') - 1
        left = np.maximum(idx, 0)
        since = times - t[left]
        before = idx < 0
        after = idx >= t.size - 1
        gap = ~before & ~after & (t[np.minimum(idx + 1, t.size - 1)] - t[left] > limit)
        values[gap] = a[left[gap]]
        held_before = before & (t[0] - times <= limit)
        held_after = after & (since > 0.0) & (since <= limit)
        held_in_gap = gap & (since <= limit)
        stale = (before & ~held_before) | (after & (since > limit)) | (gap & ~held_in_gap)
        if self._stale_policy == 'zero':
            values[stale] = 0.0
        counts = [int(np.count_nonzero(mask))
                  for mask in (held_before, held_after, held_in_gap, stale)]
        self._count(PointCounts(times.size - sum(counts), *counts))
        return values

    def values_on_grid(self, k0: float, per: float, count: int, dt: float,
                       out: np.ndarray | None = None) -> np.ndarray:
        """values_at((k0 + per * arange(count)) * dt), the model's uniform grid: one compiled
        walk in the common case (every point between samples), the general rule otherwise;
        written into ``out`` (count,) when given, e.g. a column of the caller's rows."""
        out = np.empty(count) if out is None else out
        t = self._t[self._lo:self._hi]
        widest = self._interp_grid(t, self._a[self._lo:self._hi], float(k0), float(per),
                                   float(dt), out)
        if widest <= self._stale_after_s:
            self._count(PointCounts(interpolated=count))
        else:
            out[:] = self.values_at((k0 + per * np.arange(count)) * dt)
        return out

    def _all_interpolated(self, t: np.ndarray, times: np.ndarray) -> bool:
        """The common case, checked cheaply: every point lies between samples no gap apart."""
        first, last = float(times.min()), float(times.max())
        if first < t[0] or last > t[-1]:
            return False
        lo = int(np.searchsorted(t, first, side='right')) - 1
        hi = int(np.searchsorted(t, last, side='left'))
        span = t[lo:hi + 1]
        return span.size < 2 or float(np.max(np.diff(span))) <= self._stale_after_s

    def _count(self, counts: PointCounts) -> None:
        self.last_counts = counts
        for name, n in zip(PointCounts._fields, counts):
            self.totals[name] += n
