"""ISO 5982:2001 idealised seat-to-head transmissibility of seated subjects (Annex C).

The standard's reference curve for vertical vibration, given as a rational function of
s = j f with f in Hz (not rad/s):

    H(s) = K (s^2 + A1 s + B1)(s^2 + A2 s + B2)(s^2 + A3 s + B3)
             / ((s^2 + C1 s + D1)(s^2 + C2 s + D2)(s^2 + C3 s + D3)(s^2 + C4 s + D4))

It is defined over 0.5-20 Hz; outside that band there is no reference, so the band is part of
the answer. Plotted beside the model's response it tells how far a preset is from the mean
seated human.
"""

from __future__ import annotations

import numpy as np

K = 275.0
A = (13.16, 4.24, 3.62)
B = (149.65, 38.0, 9.83)
C = (28.21, 10.69, 3.67, 3.78)
D = (324.0, 121.0, 30.25, 12.96)
VALID_BAND_HZ = (0.5, 20.0)


def seat_to_head(freqs_hz) -> np.ndarray:
    """Complex H(j f) at ``freqs_hz``; ValueError for a frequency outside VALID_BAND_HZ."""
    f = np.asarray(freqs_hz, dtype=float)
    low, high = VALID_BAND_HZ
    if np.any((f < low) | (f > high)) or not np.all(np.isfinite(f)):
        raise ValueError(f'the ISO 5982 seat-to-head curve is defined over {low:g}-{high:g} '
                         'Hz only')
    s = 1j * f
    numerator = np.prod([s * s + a * s + b for a, b in zip(A, B)], axis=0)
    denominator = np.prod([s * s + c * s + d for c, d in zip(C, D)], axis=0)
    return K * numerator / denominator


def band_frequencies(count: int = 200) -> np.ndarray:
    """Log-spaced frequencies over the valid band, for plotting."""
    return np.geomspace(*VALID_BAND_HZ, count)
