"""Seat velocity and displacement from measured seat acceleration, with drift control.

Plain double integration turns any accelerometer bias b into a displacement b*t^2/2 that
runs away. Here the displacement is the double integral of the acceleration passed through
a 3rd-order Butterworth high-pass of corner f_c (default 0.1 Hz):

    D(s)/A(s) = H(s)/s^2,  H(s) = s^3/(s^3 + 2wc s^2 + 2wc^2 s + wc^3),  V(s) = s D(s),

so a constant bias decays to zero displacement and velocity within a few 1/wc, velocity is
exactly the derivative of displacement, and a vibration at f passes with gain
1/sqrt(1 + (f_c/f)^6) and a phase lead of about 2*f_c/f rad (2.3 deg at 5 Hz, 11.5 deg at
1 Hz for f_c = 0.1 Hz): choose f_c well below the band of interest. corner_hz = 0 gives
plain double integration (no drift control) for clean, bias-free inputs.

The input is the model's grid (2n+1 points dt/2 apart, the first equal to the previous
call's last) taken as piecewise linear, and the filter is discretised exactly for that:
the system is split into its three first-order modes (one real, a conjugate pair), each
advanced with exact first-order-hold coefficients by a compiled recursion
(integrator_kernels.py, lfilter's). First-order sections stay well conditioned at 10 kHz,
where the poles sit 3e-5 from z = 1.
"""

from __future__ import annotations

import math

import numpy as np

from seat_occupant_sim.model import aot

_SERIES_TERMS = 12


def _phi_functions(z: complex) -> tuple[complex, complex]:
    """phi1(z) = (e^z - 1)/z and phi2(z) = (e^z - 1 - z)/z^2, accurate for small |z|."""
    if abs(z) < 0.1:
        phi1 = sum(z**k / math.factorial(k + 1) for k in range(_SERIES_TERMS))
        phi2 = sum(z**k / math.factorial(k + 2) for k in range(_SERIES_TERMS))
        return phi1, phi2
    e = complex(np.exp(z))
    return (e - 1.0) / z, (e - 1.0 - z) / z**2


class SeatIntegrator:
    """Streaming accel -> (velocity, displacement) on the substep grid, state kept between calls.

    Args:
        dt: model substep (s); the points of each call are dt/2 apart.
        corner_hz: drift-control corner f_c (>= 0; 0 = no drift control).
    """

    def __init__(self, dt: float, corner_hz: float = 0.1):
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'dt must be finite and > 0, got {dt!r}')
        if not (math.isfinite(corner_hz) and corner_hz >= 0.0):
            raise ValueError(f'corner_hz must be finite and >= 0, got {corner_hz!r}')
        self.dt = float(dt)
        self.corner_hz = float(corner_hz)
        self._h = 0.5 * self.dt
        self._first_order = aot.kernel('first_order')
        if self.corner_hz > 0.0:
            self._setup_modes(2.0 * math.pi * self.corner_hz)
        self.reset()

    def _setup_modes(self, wc: float) -> None:
        """Poles, output weights and exact FOH step coefficients of the real and complex mode."""
        poles = (complex(-wc), wc * complex(-0.5, math.sqrt(3.0) / 2.0))
        self._filters = []
        weights = []
        for pole, multiplicity in zip(poles, (1.0, 2.0)):   # the pair's conjugate: 2 Re()
            slope = 3.0 * pole**2 + 4.0 * wc * pole + 2.0 * wc**2   # d/ds of the denominator
            weights.append(multiplicity * np.array([pole**2, pole]) / slope)  # (v, d) residues
            phi1, phi2 = _phi_functions(pole * self._h)
            b0, b1 = self._h * phi2, self._h * (phi1 - phi2)
            self._filters.append((b0, b1, complex(np.exp(pole * self._h))))
        self._weights = np.array(weights)                   # (mode, output)

    def reset(self) -> None:
        """Back to rest: zero velocity and displacement."""
        self._modes = np.zeros(2, dtype=complex)
        self.velocity = 0.0
        self.displacement = 0.0

    def update(self, seat_acc: np.ndarray, at: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, displacement) at every point of seat_acc (the first is the current state),
        or only at the indices ``at``: a replay needs one point in ten of the 2n+1."""
        u = np.asarray(seat_acc, dtype=np.float64)
        if u.ndim != 1 or u.size < 1:
            raise ValueError('seat_acc must be a 1-d array of at least one point')
        if self.corner_hz == 0.0:
            velocity, displacement = self._integrate_plain(u)
            self.velocity, self.displacement = float(velocity[-1]), float(displacement[-1])
            return (velocity, displacement) if at is None else (velocity[at], displacement[at])
        modes = np.empty((2, u.size), dtype=complex)
        for mode, out, (b0, b1, pole_step) in zip(self._modes, modes, self._filters):
            self._first_order(b0, b1, pole_step, u, mode - b0 * u[0], out)
        self._modes[:] = modes[:, -1]
        velocity, displacement = self._outputs(modes if at is None else modes[:, at])
        last_v, last_d = self._outputs(self._modes[:, None])
        self.velocity, self.displacement = float(last_v[0]), float(last_d[0])
        return velocity, displacement

    def _outputs(self, modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, displacement) from the modes (2, k): their weighted sum's real part."""
        (v0, d0), (v1, d1) = self._weights
        return (v0 * modes[0] + v1 * modes[1]).real, (d0 * modes[0] + d1 * modes[1]).real

    def _integrate_plain(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact double integral of the piecewise linear input."""
        h = self._h
        dv = 0.5 * h * (u[:-1] + u[1:])
        velocity = self.velocity + np.concatenate(([0.0], np.cumsum(dv)))
        dd = h * velocity[:-1] + h * h * (u[:-1] / 3.0 + u[1:] / 6.0)
        displacement = self.displacement + np.concatenate(([0.0], np.cumsum(dd)))
        return velocity, displacement
