"""Compiled accumulation of running_ratios.RunningRatios (numba; AOT-exported in aot.py).

Apart from running_ratios.py so that a process using the ahead-of-time build never
imports numba.
"""

from numba import njit


@njit(cache=True, nogil=True)
def first_in_window(t_end, lo, hi, window_s):
    """Index of the oldest tick in rows lo..hi-1 whose end lies within window_s of the
    newest's (the newest always stays)."""
    newest = t_end[hi - 1]
    cutoff = newest - window_s + 1e-9 * max(1.0, abs(newest))
    while lo < hi - 1 and t_end[lo] < cutoff:
        lo += 1
    return lo


@njit(cache=True, nogil=True)
def push_tick(t_end, n, peak, sumsq, lo, hi, tick_end, seat, body, window_s):
    """Store one tick's figures in row hi (channel 0: seat); the window's new first row."""
    t_end[hi] = tick_end
    n[hi] = seat.shape[0]
    peak[hi, :] = 0.0
    sumsq[hi, :] = 0.0
    for k in range(seat.shape[0]):
        a = seat[k]
        peak[hi, 0] = _larger(peak[hi, 0], a)
        sumsq[hi, 0] += a * a
        for j in range(body.shape[1]):
            a = body[k, j]
            peak[hi, j + 1] = _larger(peak[hi, j + 1], a)
            sumsq[hi, j + 1] += a * a
    return first_in_window(t_end, lo, hi + 1, window_s)


@njit(cache=True, inline='always')
def _larger(peak, a):
    """The new max |a|; a NaN stays NaN (as numpy's max would keep it). Scalars only: an
    inlined helper taking the arrays cost ~20x more (reference counting per sample)."""
    m = abs(a)
    return m if m > peak or m != m else peak


@njit(cache=True, nogil=True)
def push_ticks(t_end, n, peak, sumsq, lo, hi, tick_ends, bounds, seat, body, window_s,
               window_peak, window_sumsq, window_n):
    """push_tick for consecutive ticks, tick i the samples bounds[i]:bounds[i + 1] stored in
    row hi + i; after tick i, the window's peak per channel (numpy's max: a NaN stays), its
    sum of squares per channel (added row after row, as numpy sums the rows) and its sample
    count go to window_peak[i], window_sumsq[i] and window_n[i]. Returns the window's first
    row after the last tick."""
    for i in range(tick_ends.shape[0]):
        row = hi + i
        a, b = bounds[i], bounds[i + 1]
        lo = push_tick(t_end, n, peak, sumsq, lo, row, tick_ends[i], seat[a:b], body[a:b],
                       window_s)
        count = 0
        for r in range(lo, row + 1):
            count += n[r]
        window_n[i] = count
        for channel in range(peak.shape[1]):
            best = peak[lo, channel]
            total = sumsq[lo, channel]
            for r in range(lo + 1, row + 1):
                m = peak[r, channel]
                if best == best and (m > best or m != m):
                    best = m
                total += sumsq[r, channel]
            window_peak[i, channel] = best
            window_sumsq[i, channel] = total
    return lo
