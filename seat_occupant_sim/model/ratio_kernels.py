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
        _accumulate(peak, sumsq, hi, 0, seat[k])
        for j in range(body.shape[1]):
            _accumulate(peak, sumsq, hi, j + 1, body[k, j])
    return first_in_window(t_end, lo, hi + 1, window_s)


@njit(cache=True, inline='always')
def _accumulate(peak, sumsq, row, channel, a):
    """max |a| and sum a^2; a NaN stays NaN in both (as numpy's max would keep it)."""
    m = abs(a)
    if m > peak[row, channel] or m != m:
        peak[row, channel] = m
    sumsq[row, channel] += a * a
