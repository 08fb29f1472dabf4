"""Equations of motion in seat-relative coordinates: the readable reference (plain Python).

With y_i = z_i - z_seat (displacement from static equilibrium relative to the seat, so gravity
is absent), every body feels -m_i a_seat and the elements tied to the pelvis see y_i itself:

    m_i y_i'' = sum of element forces on i + friction on i + active force on i - m_i a_seat

An element joining a to b with d = y_a - y_b pushes a with -(K1 d + K3 d^3 + C1 d' + C3 d'^3)
and b with the opposite. The compiled kernels (kernels.py) implement the same equations and the
tests check both agree; this file is the one to read.
"""

from collections.abc import Sequence

from seat_occupant_sim.model.forcing import pulse_force
from seat_occupant_sim.model.friction import friction_on_back
from seat_occupant_sim.model.params import ModelParams
from seat_occupant_sim.model.topology import BACK, PELVIS, TORSO


def body_forces(params: ModelParams, y: Sequence[float], v: Sequence[float], a_seat: float,
                heart_phase_beats: float, heart_hz: float) -> list[float]:
    """All forces on each body (N) except the back-torso friction."""
    force = [-body.mass * a_seat for body in params.bodies]
    for pulse in (params.heartbeat, params.diaphragm):
        force[pulse.body] += pulse_force(pulse, heart_phase_beats, heart_hz)
    for e in params.elements:
        d = y[e.a] - (0.0 if e.b == PELVIS else y[e.b])
        dv = v[e.a] - (0.0 if e.b == PELVIS else v[e.b])
        f = -(e.k1 * d + e.k3 * d ** 3 + e.c1 * dv + e.c3 * dv ** 3)
        force[e.a] += f
        if e.b != PELVIS:
            force[e.b] -= f
    return force


def relative_accelerations(params: ModelParams, y: Sequence[float], v: Sequence[float],
                           a_seat: float, heart_phase_beats: float,
                           heart_hz: float) -> list[float]:
    """y'' of each body (m/s^2, relative to the seat) for a seat acceleration a_seat (m/s^2)."""
    force = body_forces(params, y, v, a_seat, heart_phase_beats, heart_hz)
    masses = params.masses
    f_back = friction_on_back(params.friction, v[TORSO] - v[BACK], force[BACK], force[TORSO],
                              masses[BACK], masses[TORSO])
    force[BACK] += f_back
    force[TORSO] -= f_back
    return [f / m for f, m in zip(force, masses)]


def state_derivative(params: ModelParams, x: Sequence[float], a_seat: float,
                     heart_phase_beats: float, heart_hz: float) -> list[float]:
    """d/dt of the 12-state x = (y_0..y_5, y'_0..y'_5)."""
    y, v = x[:6], x[6:]
    return list(v) + relative_accelerations(params, y, v, a_seat, heart_phase_beats, heart_hz)
