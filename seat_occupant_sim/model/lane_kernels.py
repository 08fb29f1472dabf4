"""kernels.advance for several models at once, in lockstep: one candidate per lane (numba).

Why: a comfort prediction steps many candidates through copies of one model. Stepped one
after another, each RK stage is a short chain of dependent scalar operations and the heart
pulses are evaluated again for every candidate. In lockstep, each operation of the equations
runs over a row of lanes (arrays (12, lanes), lanes innermost), which the compiler turns
into SIMD loops (AVX2 here: 16 lanes step 1.5-1.7x, 32 2.3x as fast as one by one), and
the pulse forces, the same for every lane (one heart phase), are evaluated once.

The operations and their order are kernels.py's, lane by lane, so every lane's results are
those of kernels.advance bit for bit (test/test_lane_kernels.py checks it for each
friction law and topology); an edit to the equations there must be made here too.
Karnopp's stick/slip choice is written as a choice between two computed values, so that the
loop over lanes has no branch.
"""

import numpy as np
from numba import njit

from seat_occupant_sim.model.kernels import (JOINS_BACK, JOINS_TORSO, pulse_forces,
                                             step_coefficients)
from seat_occupant_sim.model.packing import COEF, FRICTION, MASS, PULSE, PULSE_SIZE
from seat_occupant_sim.model.topology import BACK, TORSO


@njit(cache=True, nogil=True, error_model='numpy')
def _derivative(src, a_seat, pulse_0, pulse_1, q, joins, dst, lanes):
    """dst = d/dt of the states src, lane by lane, as kernels._derivative."""
    for i in range(6):
        mass = q[MASS + i]
        for c in range(lanes):
            dst[i, c] = src[6 + i, c]
            dst[6 + i, c] = -mass * a_seat[c]
    if q[PULSE] != 0.0:
        row = 6 + int(q[PULSE + 1])
        for c in range(lanes):
            dst[row, c] += pulse_0
    if q[PULSE + PULSE_SIZE] != 0.0:
        row = 6 + int(q[PULSE + PULSE_SIZE + 1])
        for c in range(lanes):
            dst[row, c] += pulse_1
    for e in range(len(joins)):
        a = joins[e][0]
        b = joins[e][1]
        o = COEF + 4 * e
        k1, k3, c1, c3 = q[o], q[o + 1], q[o + 2], q[o + 3]
        if b >= 0:
            for c in range(lanes):
                d = src[a, c] - src[b, c]
                dv = src[6 + a, c] - src[6 + b, c]
                f = -(k1 * d + k3 * d * d * d + c1 * dv + c3 * dv * dv * dv)
                dst[6 + a, c] += f
                dst[6 + b, c] -= f
        else:
            for c in range(lanes):
                d = src[a, c]
                dv = src[6 + a, c]
                dst[6 + a, c] += -(k1 * d + k3 * d * d * d + c1 * dv + c3 * dv * dv * dv)
    force = q[FRICTION + 1]
    if force > 0.0:
        law = q[FRICTION]
        v_eps = q[FRICTION + 2]
        if law == 1.0:
            m_b = q[MASS + BACK]
            m_t = q[MASS + TORSO]
            reduced = m_b * m_t / (m_b + m_t)
            for c in range(lanes):
                slip = src[6 + TORSO, c] - src[6 + BACK, c]
                stick = reduced * (dst[6 + TORSO, c] / m_t - dst[6 + BACK, c] / m_b
                                   + slip / q[FRICTION + 3])
                stick = min(force, max(-force, stick))
                slide = force if slip > 0.0 else (-force if slip < 0.0 else 0.0)
                f_back = stick if abs(slip) < v_eps else slide
                dst[6 + BACK, c] += f_back
                dst[6 + TORSO, c] -= f_back
        else:
            for c in range(lanes):
                slip = src[6 + TORSO, c] - src[6 + BACK, c]
                if law == 0.0:
                    f_back = force * np.tanh(slip / v_eps)
                else:
                    f_back = force if slip > 0.0 else (-force if slip < 0.0 else 0.0)
                dst[6 + BACK, c] += f_back
                dst[6 + TORSO, c] -= f_back
    for i in range(6):
        mass = q[MASS + i]
        for c in range(lanes):
            dst[6 + i, c] /= mass


@njit(cache=True, error_model='numpy', inline='always')
def _derivative_of(src, a_seat, pulse_0, pulse_1, q, anchor, dst, lanes):
    """_derivative for the topology ``anchor`` (kernels.derivative's dispatch)."""
    if anchor == 0:
        _derivative(src, a_seat, pulse_0, pulse_1, q, JOINS_TORSO, dst, lanes)
    else:
        _derivative(src, a_seat, pulse_0, pulse_1, q, JOINS_BACK, dst, lanes)


@njit(cache=True, nogil=True, error_model='numpy')
def advance_lanes(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out):
    """kernels.advance for each lane: n = (len(seat) - 1) // 2 steps of dt.

    w: (6, 12, lanes) workspace laid out as integrators.WORK_SHAPE per lane (w[5] the
    states, updated in place; w[0] left at the derivative at the end). seat: (2n + 1, lanes),
    each lane's seat acceleration at t, t + dt/2, ..., t + n dt; phase0: the heart phase at t
    (one for every lane). Fills acc_out[:n, :, :] (steps, bodies, lanes) with the absolute
    accelerations at each step's end (the caller checks the lanes stay finite).
    """
    lanes = w.shape[2]
    n = (seat.shape[0] - 1) // 2
    a10, a20, a21, a30, a31, a32, b0, b1, b2, b3, c1, c2 = step_coefficients(method, dt)
    k0, k1, k2, k3, stage, y = w[0], w[1], w[2], w[3], w[4], w[5]
    beats_per_step = heart_hz * dt
    p0, p1 = pulse_forces(q, phase0, heart_hz)
    _derivative_of(y, seat[0], p0, p1, q, anchor, k0, lanes)
    for s in range(n):
        phase = phase0 + beats_per_step * s
        p0, p1 = pulse_forces(q, phase + beats_per_step * c1, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a10 * k0[i, c]
        _derivative_of(stage, seat[2 * s + 1], p0, p1, q, anchor, k1, lanes)
        if c2 != c1:
            p0, p1 = pulse_forces(q, phase + beats_per_step * c2, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a20 * k0[i, c] + a21 * k1[i, c]
        _derivative_of(stage, seat[2 * s + 1], p0, p1, q, anchor, k2, lanes)
        p0, p1 = pulse_forces(q, phase + beats_per_step, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a30 * k0[i, c] + a31 * k1[i, c] + a32 * k2[i, c]
        _derivative_of(stage, seat[2 * s + 2], p0, p1, q, anchor, k3, lanes)
        for i in range(12):
            for c in range(lanes):
                y[i, c] += b0 * k0[i, c] + b1 * k1[i, c] + b2 * k2[i, c] + b3 * k3[i, c]
        _derivative_of(y, seat[2 * s + 2], p0, p1, q, anchor, k0, lanes)
        for i in range(acc_out.shape[1]):
            for c in range(lanes):
                acc_out[s, i, c] = k0[6 + i, c] + seat[2 * s + 2, c]
