"""Running mean squares of ISO 2631-1 6.3.1, updated block by block at O(block) cost.

Blocks are (n, channels) arrays, time along axis 0, so several signals share one numpy call.
Both forms start from a zero history: the signal is taken as zero before the first sample,
which is the standard's integral applied literally to a record that starts at t = 0.
"""

import math

import numpy as np

from seat_occupant_sim.model import aot


def _check_tau(tau_s: float) -> None:
    if not (tau_s > 0.0 and math.isfinite(tau_s)):
        raise ValueError(f'running RMS time constant must be positive, got {tau_s!r}')


class LinearRunningMeanSquare:
    """(1/τ)·∫_{t−τ}^{t} a² dt: mean of the squares over the last N = round(τ·fs) samples.

    The window sum is carried from block to block (add the new squares, subtract those
    leaving the window, kept in a ring buffer of N), by one compiled pass a block
    (filter_kernels.window_sums). The carried sum is recomputed from the ring once every N
    samples so that rounding cannot build up over hours of input.
    """

    def __init__(self, tau_s: float, fs: float, channels: int = 1) -> None:
        _check_tau(tau_s)
        self.window = max(1, round(tau_s * fs))
        self._ring = np.zeros((self.window, channels))
        self._sum = np.zeros(channels)
        self._count = 0
        self._since_resync = 0
        self._window_sums = aot.kernel('window_sums')

    def reset(self) -> None:
        """Back to a zero history."""
        self._ring[:] = 0.0
        self._sum[:] = 0.0
        self._count = 0
        self._since_resync = 0

    def update(self, squares: np.ndarray) -> np.ndarray:
        """Take the squares of one (n, channels) block; return the running mean squares."""
        n = squares.shape[0]
        out = np.empty(squares.shape, order='F')
        self._window_sums(squares, self._ring, self._count, self._sum, out)
        self._count += n
        self._since_resync += n
        if self._since_resync >= self.window:
            self._sum = self._ring.sum(axis=0)
            self._since_resync = 0
        return out


class ExponentialRunningMeanSquare:
    """(1/τ)·∫_{−∞}^{t} a²·e^{(s−t)/τ} ds as the one-pole recursion y ← α·y + (1−α)·a².

    α = exp(−1/(τ·fs)); the (1−α) gain makes a constant a² come out exactly as a². Run as a
    one-pole section by the comfort filters' compiled sosfilt (the operations of lfilter's).
    """

    def __init__(self, tau_s: float, fs: float, channels: int = 1) -> None:
        _check_tau(tau_s)
        alpha = math.exp(-1.0 / (tau_s * fs))
        self._sos = np.array([[1.0 - alpha, 0.0, 0.0, 1.0, -alpha, 0.0]])
        self._zi = np.zeros((1, 2, channels))
        self._sosfilt = aot.kernel('sosfilt')

    def reset(self) -> None:
        """Back to a zero history."""
        self._zi[:] = 0.0

    def update(self, squares: np.ndarray) -> np.ndarray:
        """Take the squares of one (n, channels) block; return the running mean squares."""
        out = np.empty(squares.shape)
        self._sosfilt(self._sos, squares, self._zi, out)
        return out
