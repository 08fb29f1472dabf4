"""The equations of motion, written once: the forces on the bodies and their accelerations.

With y_i = z_i - z_seat (displacement from static equilibrium relative to the seat, so gravity
is absent), every body feels -m_i a_seat and the elements tied to the pelvis see y_i itself:

    m_i y_i'' = sum of element forces on i + friction on i + active force on i - m_i a_seat

An element joining a to b with d = y_a - y_b pushes a with -(K1 d + K3 d^3 + C1 d' + C3 d'^3)
and b with the opposite. The friction between back and torso is one of the laws of
friction.py (tanh, karnopp, signum); the heartbeat and diaphragm pulses are forcing.py's.

Why one file: every variant of the model is produced from these functions, so an edit to the
model is made here and nowhere else. They are plain Python in the subset numba compiles, over
*lanes*: they read the states w[src] (12, lanes) (y_0..y_5, y'_0..y'_5, one column per model)
of a workspace w (rows, 12, lanes) and write the derivatives into w[dst], with the seat
accelerations seat[row] (lanes,) and the parameters the flat vector q of packing.py. Whole
arrays and row numbers, and few functions, because every array handed to an inlined function
costs reference counting in the step loop. From them:

- the reference (dynamics.py, Simulator backend 'python') runs them as plain Python on one lane;
- the scalar kernel (kernels.py) runs them compiled by numba (jit_module.compile_functions,
  inlined) on a one-lane view of its workspace, ``lanes`` the constant 1, so the compiler
  drops the lane loops and the code is the scalar code;
- the lane kernel (lane_kernels.py) runs them compiled for many lanes; every operation is a
  loop over the lanes (lanes innermost), which the compiler turns into SIMD loops.

The operations and their order are the same in all three, so the kernels agree with each
other bit for bit and with the reference to the last bits of tanh (test_equations.py).
Karnopp's stick force is computed only in the stick band: the scalar kernel skips its
divisions when the bodies slip, and the lane loop still vectorises (both values are
computed and one chosen per lane). A seat under the pelvis (input.mounting floor, q[SEAT] on, a workspace of
integrators.SEAT_STATES rows) adds the pelvis and a suspended frame, relative to the floor:
u_p, u_f and their velocities after the body's states. The pelvis (mass m_p) moves by the
cushion's force and the body's reaction R (the opposite of the forces of the elements tied to
the pelvis on their other bodies), m_p a_p = F_cushion + R; the frame (mass m_f) by its
suspension spring, damper and end stops minus the cushion's force. The body's equations are
the ones above with the pelvis's absolute acceleration a_p in place of a_seat, so the seat's
resonance moves with the occupant's. Without a frame (m_f 0) the cushion sits on the floor.
A new element is an entry in topology.ELEMENT_JOINS (its coefficients in the
presets and packing's layout of q); a new body a name in topology.BODY_NAMES, its mass in
q, and a state twice as long by two (integrators.WORK_SHAPE): each reaches every variant
through JOINS, BODIES and q.
"""

import numpy as np

from seat_occupant_sim.model.packing import COEF, FRICTION, MASS, PULSE, PULSE_SIZE, SEAT
from seat_occupant_sim.model.topology import (BACK, BODY_NAMES, ELEMENT_NAMES, THORAX_ANCHORS,
                                              TORSO, element_joins)

BODIES = len(BODY_NAMES)
JOINS = tuple(tuple(element_joins(name, anchor) for name in ELEMENT_NAMES)
              for anchor in THORAX_ANCHORS)
JOINS_TORSO, JOINS_BACK = JOINS
SEAT_PELVIS_ACC = 2 * BODIES + 2
"""Row of the pelvis's acceleration in a derivative with a seat (integrators.SEAT_STATES)."""
"""(a, b) bodies of each element for each thorax anchor, -1 = pelvis: compile-time constants
for the kernels (with the joins read from an array at run time, a step cost 20 % more)."""


def pulse_force(q, o, phase, heart_hz):
    """Force (N, upward) of the pulse whose parameters start at q[o] (packing's layout), at
    heart phase ``phase`` (beats since its clock started); 0 when the pulse is disabled."""
    if q[o] == 0.0:
        return 0.0
    period = q[o + 2]
    into = phase - np.floor(phase / period) * period
    if into >= q[o + 3]:
        return 0.0
    s = into / q[o + 3]
    shape = q[o + 6]
    if shape == 0.0:
        unit = np.sin(np.pi * s)
    elif shape == 1.0:
        unit = np.sin(np.pi * s) ** 2
    elif shape == 2.0:
        unit = 1.0 - abs(2.0 * s - 1.0)
    else:
        unit = 1.0
    return (q[o + 4] + q[o + 5] * heart_hz / period) * unit


def pulse_forces(q, phase, heart_hz):
    """(heartbeat force, diaphragm force) at heart phase ``phase``.

    Apart from derivative() because RK stages share times: RK4 and RK-Gill evaluate at
    t, t + dt/2 (twice) and t + dt, and t + dt is the next step's t, so a step needs two
    pulse evaluations (sin, floor) instead of four; and the pulses are the same for every
    lane (one heart phase), so they are evaluated once for all.
    """
    return pulse_force(q, PULSE, phase, heart_hz), pulse_force(q, PULSE + PULSE_SIZE, phase,
                                                                heart_hz)


def derivative(w, src, seat, row, pulse_0, pulse_1, q, joins, dst, lanes):
    """w[dst] = d/dt of the states w[src] (12, lanes): velocities and accelerations, for the
    seat accelerations seat[row] (lanes,), the pulse forces of pulse_forces() and the
    topology ``joins`` (one of JOINS)."""
    for i in range(BODIES):   # velocities; forces: the seat's inertia
        mass = q[MASS + i]
        for c in range(lanes):
            w[dst, i, c] = w[src, BODIES + i, c]
            w[dst, BODIES + i, c] = -mass * seat[row, c]
    if q[PULSE] != 0.0:       # the heartbeat and the diaphragm
        body = BODIES + int(q[PULSE + 1])
        for c in range(lanes):
            w[dst, body, c] += pulse_0
    if q[PULSE + PULSE_SIZE] != 0.0:
        body = BODIES + int(q[PULSE + PULSE_SIZE + 1])
        for c in range(lanes):
            w[dst, body, c] += pulse_1
    for e in range(len(joins)):   # the elements, b = -1 the pelvis
        a = joins[e][0]
        b = joins[e][1]
        o = COEF + 4 * e
        k1, k3, c1, c3 = q[o], q[o + 1], q[o + 2], q[o + 3]
        if b >= 0:
            for c in range(lanes):
                d = w[src, a, c] - w[src, b, c]
                dv = w[src, BODIES + a, c] - w[src, BODIES + b, c]
                f = -(k1 * d + k3 * d * d * d + c1 * dv + c3 * dv * dv * dv)
                w[dst, BODIES + a, c] += f
                w[dst, BODIES + b, c] -= f
        else:
            for c in range(lanes):
                d = w[src, a, c]
                dv = w[src, BODIES + a, c]
                w[dst, BODIES + a, c] += -(k1 * d + k3 * d * d * d + c1 * dv + c3 * dv * dv * dv)
    force = q[FRICTION + 1]   # the friction on the back, f(slip), slip = v_torso - v_back
    if force > 0.0:
        law = q[FRICTION]
        v_eps = q[FRICTION + 2]
        back, torso = BODIES + BACK, BODIES + TORSO
        if law == 1.0:   # karnopp: in the stick band what keeps both together, clipped to F
            m_b = q[MASS + BACK]
            m_t = q[MASS + TORSO]
            for c in range(lanes):
                slip = w[src, torso, c] - w[src, back, c]
                if abs(slip) < v_eps:   # the reduced mass times the relative acceleration
                    f_back = (m_b * m_t / (m_b + m_t)) * (w[dst, torso, c] / m_t
                                                          - w[dst, back, c] / m_b
                                                          + slip / q[FRICTION + 3])
                    f_back = min(force, max(-force, f_back))
                else:
                    f_back = force if slip > 0.0 else (-force if slip < 0.0 else 0.0)
                w[dst, back, c] += f_back
                w[dst, torso, c] -= f_back
        else:            # tanh, or signum
            for c in range(lanes):
                slip = w[src, torso, c] - w[src, back, c]
                if law == 0.0:
                    f_back = force * np.tanh(slip / v_eps)
                else:
                    f_back = force if slip > 0.0 else (-force if slip < 0.0 else 0.0)
                w[dst, back, c] += f_back
                w[dst, torso, c] -= f_back
    for i in range(BODIES):   # accelerations
        mass = q[MASS + i]
        for c in range(lanes):
            w[dst, BODIES + i, c] /= mass


def spring_damper(q, o, d, dv):
    """Force on the upper end of the seat's spring and damper whose (K1, K3, C1, C3) start at
    q[o], for the upper end's displacement d and velocity dv relative to the lower end."""
    return -(q[o] * d + q[o + 1] * d * d * d + q[o + 2] * dv + q[o + 3] * dv * dv * dv)


def seat_forces(w, src, floor, row, q, joins, dst, lanes):
    """The seat's part of the derivative with a seat under the pelvis (w (rows, SEAT_STATES,
    lanes), floor accelerations floor[row] (lanes,)): the pelvis's and the frame's velocities,
    the frame's acceleration relative to the floor, and the pelvis's ABSOLUTE acceleration
    in w[dst, SEAT_PELVIS_ACC] for derivative() to read as the seat's (finish_seat() then
    makes it relative)."""
    pelvis, frame = 2 * BODIES, 2 * BODIES + 1
    v_pelvis, v_frame = 2 * BODIES + 2, 2 * BODIES + 3
    m_p, m_f = q[SEAT + 1], q[SEAT + 6]
    stop_k, stop_c, travel = q[SEAT + 11], q[SEAT + 12], q[SEAT + 13]
    for c in range(lanes):
        reaction = 0.0   # the elements tied to the pelvis pull it as they pull their bodies
        for e in range(len(joins)):
            if joins[e][1] < 0:
                a = joins[e][0]
                o = COEF + 4 * e
                d = w[src, a, c]
                dv = w[src, BODIES + a, c]
                reaction += (q[o] * d + q[o + 1] * d * d * d + q[o + 2] * dv
                             + q[o + 3] * dv * dv * dv)
        cushion = spring_damper(q, SEAT + 2, w[src, pelvis, c] - w[src, frame, c],
                                w[src, v_pelvis, c] - w[src, v_frame, c])
        w[dst, pelvis, c] = w[src, v_pelvis, c]
        w[dst, frame, c] = w[src, v_frame, c]
        w[dst, v_pelvis, c] = (cushion + reaction) / m_p
        if m_f > 0.0:
            d = w[src, frame, c]
            dv = w[src, v_frame, c]
            force = spring_damper(q, SEAT + 7, d, dv) - cushion
            over = abs(d) - travel
            if over > 0.0:   # an end stop: pushes back beyond the free travel
                force -= (stop_k * over) * (1.0 if d > 0.0 else -1.0) + stop_c * dv
            w[dst, v_frame, c] = force / m_f - floor[row, c]
        else:
            w[dst, v_frame, c] = 0.0


def finish_seat(w, floor, row, dst, lanes):
    """The pelvis's acceleration relative to the floor, once the bodies have used it."""
    for c in range(lanes):
        w[dst, SEAT_PELVIS_ACC, c] -= floor[row, c]


def floor_derivative(w, src, floor, row, pulse_0, pulse_1, q, anchor, dst, lanes):
    """derivative_of() with a seat under the pelvis: ``floor`` the floor accelerations, and
    the bodies ride the pelvis (seat_forces)."""
    # the elements tied to the pelvis are the same in both topologies
    seat_forces(w, src, floor, row, q, JOINS_TORSO, dst, lanes)
    ride = w[dst]
    if anchor == 0:
        derivative(w, src, ride, SEAT_PELVIS_ACC, pulse_0, pulse_1, q, JOINS_TORSO, dst, lanes)
    else:
        derivative(w, src, ride, SEAT_PELVIS_ACC, pulse_0, pulse_1, q, JOINS_BACK, dst, lanes)
    finish_seat(w, floor, row, dst, lanes)


def body_derivative(w, src, seat, row, pulse_0, pulse_1, q, anchor, dst, lanes):
    """derivative() for the topology ``anchor`` (packing.Packed.anchor), its joins a constant,
    with the pelvis on the seat."""
    if anchor == 0:
        derivative(w, src, seat, row, pulse_0, pulse_1, q, JOINS_TORSO, dst, lanes)
    else:
        derivative(w, src, seat, row, pulse_0, pulse_1, q, JOINS_BACK, dst, lanes)


def has_seat(q):
    """Whether q has a seat under the pelvis (input.mounting floor): which equations apply."""
    return q[SEAT] != 0.0


def derivative_of(w, src, seat, row, pulse_0, pulse_1, q, anchor, dst, lanes):
    """body_derivative(); floor_derivative() with a seat in q (input.mounting floor: ``seat``
    is the floor)."""
    if has_seat(q):
        floor_derivative(w, src, seat, row, pulse_0, pulse_1, q, anchor, dst, lanes)
    else:
        body_derivative(w, src, seat, row, pulse_0, pulse_1, q, anchor, dst, lanes)
