"""The model linearised about static equilibrium: matrices, exact frequency response, modes.

About y = y' = 0 the cubic terms vanish (their slopes are zero there), leaving M y'' + C y' +
K y = -M 1 a_seat. Friction has no slope at zero slip, so it enters as one of two limits:
'stick' (back and torso move as one, which is what a 320 N Coulomb force does to small motions)
or 'slip' (the constant force dropped). The default, 'auto', sticks when the preset has friction.
For the linear preset (no cubic terms, no friction) the frequency response is the exact
steady-state answer the time-domain simulation must reproduce.

With a seat under the pelvis (params.seat) floor_response() linearises the whole: the bodies,
the pelvis and the suspended frame in coordinates relative to the floor (the end stops, beyond
the free travel, do not act about rest), which is what the seat's transmissibility with the
occupant on it is.
"""

from dataclasses import dataclass

import numpy as np

from seat_occupant_sim.model.params import ModelParams
from seat_occupant_sim.model.topology import BACK, PELVIS, TORSO

FRICTION_LIMITS = ('auto', 'stick', 'slip')


class NotLinearError(ValueError):
    """The exact frequency response asked of a model that is not linear."""


def linear_matrices(params: ModelParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K), each 6x6, of the seat-relative equations linearised about equilibrium."""
    m = np.diag(params.masses)
    c, k = np.zeros((6, 6)), np.zeros((6, 6))
    for e in params.elements:
        for matrix, value in ((k, e.k1), (c, e.c1)):
            matrix[e.a, e.a] += value
            if e.b != PELVIS:
                matrix[e.b, e.b] += value
                matrix[e.a, e.b] -= value
                matrix[e.b, e.a] -= value
    return m, c, k


def floor_matrices(params: ModelParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K), each 8x8, of the bodies, the pelvis (6) and the frame (7) relative to the
    floor, linearised about rest; without a suspension the frame's row only keeps it still."""
    seat = params.seat
    if seat is None:
        raise ValueError(f'{params.name} has no seat (input.mounting seat): floor_matrices '
                         'needs one')
    pelvis, frame = 6, 7
    m = np.diag(list(params.masses) + [seat.pelvis_mass, seat.frame_mass])
    c, k = np.zeros((8, 8)), np.zeros((8, 8))

    def join(a: int, b: int | None, k1: float, c1: float) -> None:
        for matrix, value in ((k, k1), (c, c1)):
            matrix[a, a] += value
            if b is not None:
                matrix[b, b] += value
                matrix[a, b] -= value
                matrix[b, a] -= value

    for e in params.elements:
        join(e.a, pelvis if e.b == PELVIS else e.b, e.k1, e.c1)
    join(pelvis, frame if seat.suspended else None, seat.cushion.k1, seat.cushion.c1)
    if seat.suspended:
        join(frame, None, seat.suspension.k1, seat.suspension.c1)
    else:
        k[frame, frame] = 1.0      # a frame that does not move: its own equation keeps it at 0
    return m, c, k


def _stick_basis(size: int = 6) -> np.ndarray:
    """size x (size - 1) map from the coordinates without the torso's (it follows the back)."""
    basis = np.delete(np.eye(size), TORSO, axis=1)
    basis[TORSO, BACK] = 1.0
    return basis


def _resolve_friction(params: ModelParams, friction: str) -> str:
    if friction not in FRICTION_LIMITS:
        raise ValueError(f'friction must be one of {FRICTION_LIMITS}, got {friction!r}')
    if friction == 'auto':
        return 'stick' if params.friction.force > 0.0 else 'slip'
    return friction


def frequency_response(params: ModelParams, freqs_hz) -> np.ndarray:
    """(n_freq, 6) complex absolute-acceleration ratio body/seat of a linear model (exact)."""
    if not params.is_linear:
        raise NotLinearError(f'{params.name} is not linear (cubic terms or friction); the exact '
                             'frequency response needs a linear preset such as '
                             'muksian_nash_1974_linear')
    return _absolute_ratio(*linear_matrices(params), np.eye(6), freqs_hz)


def linearised_response(params: ModelParams, freqs_hz, friction: str = 'auto') -> np.ndarray:
    """(n_freq, 6) complex AR body/seat of the model linearised about equilibrium (cubic
    terms dropped, friction as ``friction``'s limit): a small-motion estimate for any preset,
    exact for a linear one."""
    friction = _resolve_friction(params, friction)
    basis = _stick_basis() if friction == 'stick' else np.eye(6)
    return _absolute_ratio(*linear_matrices(params), basis, freqs_hz)


def _absolute_ratio(m, c, k, basis, freqs_hz) -> np.ndarray:
    """1 - w^2 Y of (-w^2 M + i w C + K) Y = -M 1 in the coordinates ``basis`` spans, every
    frequency in one batched solve (the fit evaluates it many times)."""
    m_r, c_r, k_r = (basis.T @ a @ basis for a in (m, c, k))
    force = basis.T @ (-m @ np.ones(6))
    w = 2.0 * np.pi * np.atleast_1d(np.asarray(freqs_hz, dtype=float))[:, None, None]
    y = np.linalg.solve(-w ** 2 * m_r + 1j * w * c_r + k_r, force[:, None])[..., 0] @ basis.T
    return 1.0 - w[:, :, 0] ** 2 * y


def floor_response(params: ModelParams, freqs_hz, friction: str = 'auto') -> np.ndarray:
    """(n_freq, 8) complex ratio of absolute accelerations to the floor's of the bodies, the
    pelvis (the seat surface, column 6: the seat's transmissibility with the occupant on it)
    and the frame (7), the model with its seat linearised about rest; the bodies relative to
    the seat surface are columns 0-5 over column 6."""
    friction = _resolve_friction(params, friction)
    m, c, k = floor_matrices(params)
    basis = _stick_basis(8) if friction == 'stick' else np.eye(8)
    m_r, c_r, k_r = (basis.T @ a @ basis for a in (m, c, k))
    force = basis.T @ (-m @ np.ones(8))
    out = np.empty((np.size(freqs_hz), 8), dtype=complex)
    for i, f in enumerate(np.atleast_1d(freqs_hz)):
        w = 2.0 * np.pi * f
        z = basis @ np.linalg.solve(-w ** 2 * m_r + 1j * w * c_r + k_r, force)
        out[i] = 1.0 - w ** 2 * z
    return out


@dataclass(frozen=True)
class LinearModes:
    """Undamped modes, their modal damping ratios and the damped system's eigenvalues."""

    frequency_hz: np.ndarray     # (r,) undamped natural frequencies, ascending
    damping_ratio: np.ndarray    # (r,) phi' C phi / (2 omega phi' M phi)
    shapes: np.ndarray           # (6, r) columns, largest |component| = +1
    eigenvalues: np.ndarray      # (2r,) of the damped first-order system, 1/s
    coupling: float              # largest off-diagonal modal damping relative to the diagonal
    friction: str                # 'stick' or 'slip'


def linear_modes(params: ModelParams, friction: str = 'auto') -> LinearModes:
    """Natural frequencies, damping ratios and mode shapes about equilibrium.

    C is not proportional to M and K, so modal damping ratios are the diagonal of the modal
    damping matrix; ``coupling`` says how far from diagonal it is, ``eigenvalues`` are exact.
    """
    friction = _resolve_friction(params, friction)
    m, c, k = linear_matrices(params)
    basis = _stick_basis() if friction == 'stick' else np.eye(6)
    m, c, k = (basis.T @ a @ basis for a in (m, c, k))
    scale = np.linalg.inv(np.linalg.cholesky(m)).T  # scale' M scale = I
    omega2, q = np.linalg.eigh(scale.T @ k @ scale)
    phi = scale @ q  # mass-normalised: phi' M phi = I
    omega = np.sqrt(omega2)
    modal_c = phi.T @ c @ phi
    zeta = np.diag(modal_c) / (2.0 * omega)
    off = modal_c - np.diag(np.diag(modal_c))
    coupling = float(np.abs(off).max() / np.abs(np.diag(modal_c)).max())
    shapes = basis @ phi
    shapes = shapes / shapes[np.abs(shapes).argmax(axis=0), np.arange(shapes.shape[1])]
    r = m.shape[0]
    a = np.block([[np.zeros((r, r)), np.eye(r)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    eigenvalues = np.linalg.eigvals(a)
    eigenvalues = eigenvalues[np.lexsort((eigenvalues.imag, np.abs(eigenvalues)))]
    return LinearModes(omega / (2.0 * np.pi), zeta, shapes, eigenvalues, coupling, friction)
