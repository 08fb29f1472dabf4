"""Compiled causal filters for the streaming comfort meters (numba; AOT-exported in model/aot.py).

scipy.signal's sosfilt and lfilter did this before, but importing scipy.signal (it pulls in
scipy.stats, optimize, interpolate, ...) was much of the live node's memory and most of its
start-up time (docs/performance.md). The recursion is scipy's (transposed direct form II, same
operation order), so the samples agree with sosfilt's to rounding (tests compare them).
"""

from numba import njit


@njit(cache=True, nogil=True, error_model='numpy')
def sosfilt(sos, x, zi, out):
    """out = the cascade of biquads ``sos`` (rows [b0 b1 b2 1 a1 a2]) applied to x along
    axis 0, column by column, from and into the state zi (sections, 2, columns)."""
    for k in range(x.shape[0]):
        for j in range(x.shape[1]):
            value = x[k, j]
            for s in range(sos.shape[0]):
                y = sos[s, 0] * value + zi[s, 0, j]
                zi[s, 0, j] = sos[s, 1] * value - sos[s, 4] * y + zi[s, 1, j]
                zi[s, 1, j] = sos[s, 2] * value - sos[s, 5] * y
                value = y
            out[k, j] = value


@njit(cache=True, nogil=True, error_model='numpy')
def window_sums(squares, ring, count, total, out):
    """The running sums of the last N = len(ring) samples of ``squares`` (n, channels), from
    the carried ``total`` (channels,) and the ring of the last N samples (slot of sample k:
    (count + k) mod N), both brought up to date; out[k] = max(sum, 0) / N, column by column
    (out in order F, as squares come from the meters). Each sum is the carried total plus
    the cumulative sum of (new − leaving) within the block, numpy's order (running.py did
    this with numpy calls), so the figures did not change by a bit."""
    size = ring.shape[0]
    for j in range(squares.shape[1]):
        within, slot, base = 0.0, count % size, total[j]
        for k in range(squares.shape[0]):
            leaving = ring[slot, j] if k < size else squares[k - size, j]
            within += squares[k, j] - leaving
            ring[slot, j] = squares[k, j]
            value = base + within
            out[k, j] = (0.0 if value < 0.0 else value) / size      # np.maximum's, NaN kept
            slot += 1
            if slot == size:
                slot = 0
        total[j] = base + within
