"""Compiled fast path (numba): the equations of dynamics.py on flat arrays, a tick per call.

Compiled once and cached on disk (``cache=True``, in __pycache__ next to this file, or under
NUMBA_CACHE_DIR); later processes load the machine code instead of compiling. Nothing here
allocates: the caller owns every buffer, so a tick costs only arithmetic. The topology arrives
as compile-time constants (JOINS, one tuple per thorax anchor, from topology.py; ModelParams
checks its elements against the same joins): with the joins read from an array at run
time, a step cost 20 % more. The workspace ``w`` has the layout of
integrators.WORK_SHAPE (stage derivatives, stage state, state).
"""

import numpy as np
from numba import njit

from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS
from seat_occupant_sim.model.packing import (COEF, FRICTION, MASS, PULSE, PULSE_SIZE, TAB_A,
                                             TAB_B, TAB_C)
from seat_occupant_sim.model.topology import (BACK, ELEMENT_NAMES, THORAX_ANCHORS, TORSO,
                                              element_joins)

JOINS = tuple(tuple(element_joins(name, anchor) for name in ELEMENT_NAMES)
              for anchor in THORAX_ANCHORS)
JOINS_TORSO, JOINS_BACK = JOINS  # (a, b) bodies of each element, -1 = pelvis


@njit(cache=True, error_model='numpy', inline='always')
def _pulse(q, o, phase, heart_hz):
    """Force of the pulse whose parameters start at q[o], at heart phase ``phase`` (beats)."""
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


@njit(cache=True, error_model='numpy', inline='always')
def step_coefficients(method, dt):
    """The Runge-Kutta tableau of ``method`` for a step dt: (a10, a20, a21, a30, a31, a32,
    b0, b1, b2, b3) times dt and the stage times c1, c2 (fractions of dt)."""
    return (TAB_A[method, 1, 0] * dt, TAB_A[method, 2, 0] * dt, TAB_A[method, 2, 1] * dt,
            TAB_A[method, 3, 0] * dt, TAB_A[method, 3, 1] * dt, TAB_A[method, 3, 2] * dt,
            TAB_B[method, 0] * dt, TAB_B[method, 1] * dt, TAB_B[method, 2] * dt,
            TAB_B[method, 3] * dt, TAB_C[method, 1], TAB_C[method, 2])


@njit(cache=True, error_model='numpy', inline='always')
def pulse_forces(q, phase, heart_hz):
    """(heartbeat force, diaphragm force) at heart phase ``phase``, 0 where disabled.

    Apart from derivative() because RK stages share times: RK4 and RK-Gill evaluate at
    t, t + dt/2 (twice) and t + dt, and t + dt is the next step's t, so a step needs two
    pulse evaluations (sin, floor) instead of four.
    """
    first = _pulse(q, PULSE, phase, heart_hz) if q[PULSE] != 0.0 else 0.0
    o = PULSE + PULSE_SIZE
    second = _pulse(q, o, phase, heart_hz) if q[o] != 0.0 else 0.0
    return first, second


@njit(cache=True, error_model='numpy', inline='always')
def derivative(w, src, a_seat, pulse_0, pulse_1, q, anchor, dst):
    """w[dst] = d/dt of the state w[src] (see dynamics.state_derivative), with the pulse
    forces from pulse_forces() at the same instant; ``anchor`` as in packing.Packed."""
    if anchor == 0:
        _derivative(w, src, a_seat, pulse_0, pulse_1, q, JOINS_TORSO, dst)
    else:
        _derivative(w, src, a_seat, pulse_0, pulse_1, q, JOINS_BACK, dst)


@njit(cache=True, error_model='numpy', inline='always')
def _derivative(w, src, a_seat, pulse_0, pulse_1, q, joins, dst):
    """derivative() for the topology ``joins`` (inlined with a constant tuple)."""
    for i in range(6):
        w[dst, i] = w[src, 6 + i]
        w[dst, 6 + i] = -q[MASS + i] * a_seat
    if q[PULSE] != 0.0:
        w[dst, 6 + int(q[PULSE + 1])] += pulse_0
    if q[PULSE + PULSE_SIZE] != 0.0:
        w[dst, 6 + int(q[PULSE + PULSE_SIZE + 1])] += pulse_1
    for e in range(len(joins)):
        a = joins[e][0]
        b = joins[e][1]
        d = w[src, a]
        dv = w[src, 6 + a]
        if b >= 0:
            d -= w[src, b]
            dv -= w[src, 6 + b]
        o = COEF + 4 * e
        f = -(q[o] * d + q[o + 1] * d * d * d + q[o + 2] * dv + q[o + 3] * dv * dv * dv)
        w[dst, 6 + a] += f
        if b >= 0:
            w[dst, 6 + b] -= f
    force = q[FRICTION + 1]
    if force > 0.0:
        slip = w[src, 6 + TORSO] - w[src, 6 + BACK]
        law = q[FRICTION]
        if law == 0.0:
            f_back = force * np.tanh(slip / q[FRICTION + 2])
        elif law == 1.0 and abs(slip) < q[FRICTION + 2]:
            m_b = q[MASS + BACK]
            m_t = q[MASS + TORSO]
            f_back = (m_b * m_t / (m_b + m_t)) * (w[dst, 6 + TORSO] / m_t - w[dst, 6 + BACK] / m_b
                                                  + slip / q[FRICTION + 3])
            f_back = min(force, max(-force, f_back))
        else:
            f_back = force if slip > 0.0 else (-force if slip < 0.0 else 0.0)
        w[dst, 6 + BACK] += f_back
        w[dst, 6 + TORSO] -= f_back
    for i in range(6):
        w[dst, 6 + i] /= q[MASS + i]


@njit(cache=True, nogil=True, error_model='numpy')
def advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out):
    """n = (len(seat) - 1) // 2 steps of dt from the state w[5] (updated in place).

    seat: seat acceleration at t, t + dt/2, ..., t + n dt. phase0: heart phase (beats) at t.
    Fills acc_out[:n] (absolute accelerations of the first acc_out.shape[1] bodies) and
    disp_out[:n] (the first disp_out.shape[1] state entries: 1 = the head's relative
    displacement, 6 = all, 12 = and relative velocities) at each step's end; leaves the
    derivative at the end in w[0] (its [6:] is y''). Returns whether the final state and
    derivative are finite (checked here: it costs the caller a numpy call).
    """
    n = (seat.shape[0] - 1) // 2
    a10, a20, a21, a30, a31, a32, b0, b1, b2, b3, c1, c2 = step_coefficients(method, dt)
    beats_per_step = heart_hz * dt
    p0, p1 = pulse_forces(q, phase0, heart_hz)
    derivative(w, 5, seat[0], p0, p1, q, anchor, 0)
    for s in range(n):
        phase = phase0 + beats_per_step * s
        p0, p1 = pulse_forces(q, phase + beats_per_step * c1, heart_hz)
        for i in range(12):
            w[4, i] = w[5, i] + a10 * w[0, i]
        derivative(w, 4, seat[2 * s + 1], p0, p1, q, anchor, 1)
        if c2 != c1:
            p0, p1 = pulse_forces(q, phase + beats_per_step * c2, heart_hz)
        for i in range(12):
            w[4, i] = w[5, i] + a20 * w[0, i] + a21 * w[1, i]
        derivative(w, 4, seat[2 * s + 1], p0, p1, q, anchor, 2)
        p0, p1 = pulse_forces(q, phase + beats_per_step, heart_hz)
        for i in range(12):
            w[4, i] = w[5, i] + a30 * w[0, i] + a31 * w[1, i] + a32 * w[2, i]
        derivative(w, 4, seat[2 * s + 2], p0, p1, q, anchor, 3)
        for i in range(12):
            w[5, i] += b0 * w[0, i] + b1 * w[1, i] + b2 * w[2, i] + b3 * w[3, i]
        derivative(w, 5, seat[2 * s + 2], p0, p1, q, anchor, 0)
        for i in range(acc_out.shape[1]):
            acc_out[s, i] = w[0, 6 + i] + seat[2 * s + 2]
        for i in range(disp_out.shape[1]):
            disp_out[s, i] = w[5, i]
    for i in range(12):
        if not (np.isfinite(w[5, i]) and np.isfinite(w[0, i])):
            return False
    return True


@njit(cache=True, nogil=True, error_model='numpy')
def settle_periodic(w, seat_cycle, seat_disp_cycle, heart_hz, dt, method, q, anchor, acc_buf,
                    disp_buf, head_prev, tol, hold, max_cycles, fixed_cycles):
    """Repeat one seat cycle (2n+1 accelerations, n displacements at step ends) from w[5].

    With fixed_cycles >= 0 runs exactly that many cycles. Otherwise stops once the absolute
    head displacement repeats the previous cycle's to tol (relative to its peak) for ``hold``
    cycles in a row, or after max_cycles. Returns (cycles run, criterion met).
    """
    n = seat_disp_cycle.shape[0]
    beats_per_cycle = heart_hz * dt * n
    good = 0
    cycles = 0
    limit = fixed_cycles if fixed_cycles >= 0 else max_cycles
    while cycles < limit:
        phase0 = (beats_per_cycle * cycles) % PHASE_WRAP_BEATS
        advance(w, seat_cycle, phase0, heart_hz, dt, method, q, anchor, acc_buf, disp_buf)
        change = 0.0
        peak = 0.0
        for j in range(n):
            head = disp_buf[j, 0] + seat_disp_cycle[j]
            change = max(change, abs(head - head_prev[j]))
            peak = max(peak, abs(head))
            head_prev[j] = head
        cycles += 1
        if fixed_cycles >= 0:
            continue
        if cycles > 1 and change <= tol * peak:
            good += 1
            if good >= hold:
                return cycles, True
        else:
            good = 0
    return cycles, fixed_cycles >= 0
