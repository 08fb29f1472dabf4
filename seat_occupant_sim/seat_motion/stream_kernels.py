"""Compiled interpolation of a SampleStream on a uniform grid (numba; AOT-exported in model/aot.py).

np.interp searches the samples for every point; the model's grid is uniform and sorted,
so one walk through both is enough, and each interval's slope is worked out once for the
several grid points inside it (the same expression, so the same bits as at every point): a
division a point was what the walk spent its time on (docs/performance.md). A module of its
own so that a process using the ahead-of-time build never imports numba.
"""

import math

from numba import njit


@njit(cache=True, nogil=True)
def interp_grid(t, a, k0, per, dt, out):
    """out[i] = the samples (t, a) linearly interpolated at (k0 + per·i)·dt, as np.interp.

    Returns the widest sample interval the grid spans (inf when the grid reaches outside
    [t[0], t[-1]]: then out is not filled), so the caller can tell whether every point was
    between samples no more than its stale limit apart.
    """
    n = out.shape[0]
    m = t.shape[0]
    if n == 0:
        return 0.0
    if m < 2 or k0 * dt < t[0] or (k0 + per * (n - 1)) * dt > t[m - 1]:
        return math.inf
    j = 0
    while j < m - 2 and t[j + 1] < k0 * dt:     # samples before the grid do not count
        j += 1
    widest = 0.0
    slope = (a[j + 1] - a[j]) / (t[j + 1] - t[j])
    for i in range(n):
        x = (k0 + per * i) * dt
        if j < m - 2 and t[j + 1] < x:
            while j < m - 2 and t[j + 1] < x:
                widest = max(widest, t[j + 1] - t[j])
                j += 1
            slope = (a[j + 1] - a[j]) / (t[j + 1] - t[j])
        out[i] = slope * (x - t[j]) + a[j]
    return max(widest, t[j + 1] - t[j])
