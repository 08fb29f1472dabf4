"""Acceleration ratios (AR) of each body to the seat, in the three definitions of the model spec
(docs/model.md, "The paper's experiment and acceleration ratios").

All three are taken from the acceleration that the bodies' absolute VELOCITIES imply over whole
steady seat cycles: each velocity is expanded in its Fourier series, kept up to the
HARMONICS-th harmonic of the seat frequency and differentiated. Sampling the acceleration at
step ends instead is meaningless for the paper's signum friction: the back's acceleration
jumps by 2F/m_back at every flip, so such peaks read 6.7 (rk4) or 7.5 (rkgill) at every
frequency and fundamentals differ threefold between the two methods. The velocities are
continuous, so these ARs converge with dt for every friction law (signum's agree with
karnopp's to 0.3 % at 5-15 Hz at dt 1e-5 s); for karnopp and tanh they differ from the
step-end samples by less than 0.2 %.

- peak: max |a_body| / max |a_seat| over the window (the paper's AR);
- fundamental: amplitude of the seat-frequency Fourier component of a_body over that of a_seat,
  with the phase of body relative to seat;
- rms: rms(a_body) / rms(a_seat) (for random input).
Absolute accelerations throughout; each result says which definition it is.
"""

import numpy as np

HARMONICS = 40
"""Harmonics of the seat frequency kept: the karnopp peaks move by < 0.05 % from 20 to 40 and
to 100; signum's chatter (near the step rate) is far above them."""

RATIO_DEFINITIONS = {
    'peak': f'peak |a_body| / peak |a_seat| over whole steady seat cycles, a = d/dt of the '
            f'velocity up to its {HARMONICS}th seat harmonic',
    'fundamental': 'amplitude of the seat-frequency Fourier component of a_body over that of '
                   'a_seat, over whole steady seat cycles, a as for peak; phase of body '
                   'relative to seat',
    'rms': f'rms(a_body) / rms(a_seat) over whole steady seat cycles, a = d/dt of the velocity '
           f'up to its {HARMONICS}th seat harmonic',
}


def velocity_acceleration(velocity: np.ndarray, cycles: int, period_s: float) -> np.ndarray:
    """Acceleration at the first n of n + 1 uniform velocity samples (n + 1, ...) spanning
    exactly ``cycles`` seat periods of period_s: d/dt of their Fourier series up to HARMONICS.

    With heart forces the window is not exactly periodic (velocity[n] != velocity[0]); the
    straight line between the two is taken out before the series and its slope added after,
    else the jump at the wrap rings through the derivative (up to 0.4 extra AR at the ends).
    """
    n = velocity.shape[0] - 1
    dt = cycles * period_s / n
    jump = velocity[n] - velocity[0]
    ramp = np.multiply.outer(np.arange(n) / n, jump)
    spectrum = np.fft.rfft(velocity[:n] - ramp, axis=0)
    keep = min(HARMONICS * cycles, spectrum.shape[0] - 1)
    omega = 2.0 * np.pi / (cycles * period_s) * np.arange(1, keep + 1)
    shape = (keep,) + (1,) * (velocity.ndim - 1)
    derivative = np.zeros_like(spectrum)
    derivative[1:keep + 1] = spectrum[1:keep + 1] * (1j * omega).reshape(shape)
    return np.fft.irfft(derivative, n=n, axis=0) + jump / (n * dt)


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
