"""Acceleration ratios (AR) of each body to the seat, in the three definitions MODEL.md names.

- peak: max |a_body| / max |a_seat| over the window (the paper's AR);
- fundamental: amplitude of the first Fourier component over whole seat cycles, body over seat,
  with the phase of body relative to seat (less sensitive to friction flips);
- rms: rms(a_body) / rms(a_seat) (for random input).
Absolute accelerations throughout; each result says which definition it is.
"""

import numpy as np

RATIO_DEFINITIONS = {
    'peak': 'peak |a_body| / peak |a_seat| over whole steady seat cycles',
    'fundamental': 'amplitude of the seat-frequency Fourier component of a_body over that of '
                   'a_seat, over whole steady seat cycles; phase of body relative to seat',
    'rms': 'rms(a_body) / rms(a_seat) over whole steady seat cycles',
}


def peak_ratio(body_acc: np.ndarray, seat_acc: np.ndarray) -> np.ndarray:
    """(6,) peak ratio from (n, 6) body and (n,) seat accelerations sampled together."""
    return np.abs(body_acc).max(axis=0) / np.abs(seat_acc).max()


def rms_ratio(body_acc: np.ndarray, seat_acc: np.ndarray) -> np.ndarray:
    """(6,) rms ratio."""
    return np.sqrt(np.mean(body_acc ** 2, axis=0) / np.mean(seat_acc ** 2))


def fundamental_ratio(body_acc: np.ndarray, seat_acc: np.ndarray,
                      cycles: int) -> tuple[np.ndarray, np.ndarray]:
    """(amplitude ratio (6,), phase of body relative to seat in degrees (6,)).

    The samples must be uniformly spaced and span exactly ``cycles`` whole seat periods, so the
    seat frequency falls on DFT bin ``cycles`` and the component is exact (no leakage). Only
    that bin is computed (a dot product with its cosine and sine: half the cost of the
    two FFTs it replaces, which were 13 % of a sweep).
    """
    angle = (2.0 * np.pi * cycles / seat_acc.shape[0]) * np.arange(seat_acc.shape[0])
    basis = np.stack([np.cos(angle), -np.sin(angle)])      # real and imaginary parts
    body = basis @ body_acc
    seat = basis @ seat_acc
    ratio = (body[0] + 1j * body[1]) / (seat[0] + 1j * seat[1])
    return np.abs(ratio), np.degrees(np.angle(ratio))
