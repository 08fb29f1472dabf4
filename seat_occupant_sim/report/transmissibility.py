"""Seat-to-head transmissibility measured from a drive: the H1 estimate with its coherence.

H1(f) = G_xy(f) / G_xx(f), seat acceleration x, head acceleration y, Welch-averaged cross and
auto spectra (scipy.signal.csd and welch: Hann windows, half overlap), with the coherence
|G_xy|^2 / (G_xx G_yy) from the same spectra. H1 is unbiased by noise on the output; coherence
near 1 says the head moves linearly with the seat at that frequency, low coherence that the
estimate there is not to be trusted (friction, nonlinearity, forces of the body's own such as
the heartbeat, or no seat energy at that frequency).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

SEGMENT_S = 8.0            # 0.125 Hz resolution: several lines below the 0.5 Hz band edge
MIN_SEGMENT_S = 2.0        # coarser than 0.5 Hz resolution says nothing about 0.5-2 Hz
MIN_SEGMENTS = 4           # fewer averages: coherence is 1 by construction at one segment
BAND_HZ = (0.5, 20.0)


class NotMeasurable(ValueError):
    """The drive cannot give a transmissibility estimate; the message says why."""


@dataclass(frozen=True)
class Transmissibility:
    frequency_hz: np.ndarray
    h1: np.ndarray              # complex head/seat
    coherence: np.ndarray
    segment_s: float
    segments: int


def measure(seat: np.ndarray, head: np.ndarray, fs: float) -> Transmissibility:
    """H1 and coherence over BAND_HZ (as far as fs allows); NotMeasurable with the reason."""
    n = min(len(seat), len(head))
    segment = min(SEGMENT_S, n / fs / ((MIN_SEGMENTS + 1) / 2))   # half-overlapped segments
    if segment < MIN_SEGMENT_S:
        raise NotMeasurable(
            f'the drive is {n / fs:.1f} s long; the transmissibility needs at least '
            f'{MIN_SEGMENT_S * (MIN_SEGMENTS + 1) / 2:g} s ({MIN_SEGMENTS} half-overlapped '
            f'segments of {MIN_SEGMENT_S:g} s)')
    if not np.any(np.abs(seat[:n]) > 0):
        raise NotMeasurable('the seat does not move: nothing to transmit')
    nperseg = int(round(segment * fs))
    x, y = seat[:n], head[:n]
    f, gxy = signal.csd(x, y, fs=fs, nperseg=nperseg)
    _, gxx = signal.welch(x, fs=fs, nperseg=nperseg)
    _, gyy = signal.welch(y, fs=fs, nperseg=nperseg)
    keep = (f >= BAND_HZ[0]) & (f <= min(BAND_HZ[1], fs / 2)) & (gxx > 0)
    coherence = np.abs(gxy[keep]) ** 2 / (gxx[keep] * gyy[keep])
    segments = 1 + (n - nperseg) // (nperseg - nperseg // 2)
    return Transmissibility(f[keep], gxy[keep] / gxx[keep], coherence, nperseg / fs, segments)
