"""The scalar kernel (numba): equations.py's model stepped a tick per call, on flat arrays.

Compiled once and cached on disk (``cache=True``, in __pycache__ next to this file, or under
NUMBA_CACHE_DIR); later processes load the machine code instead of compiling. Nothing here
allocates: the caller owns every buffer, so a tick costs only arithmetic. The equations are
equations.py's, compiled inlined and run on a one-lane view of the workspace with ``lanes``
the constant 1 (see there). The workspace ``w`` has the layout of integrators.WORK_SHAPE
(stage derivatives, stage state, state).
"""

import numpy as np
from numba import njit

from seat_occupant_sim.model import equations
from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS
from seat_occupant_sim.model.integrators import SEAT_STATES, WORK_SHAPE
from seat_occupant_sim.model.jit_module import compile_functions, with_globals
from seat_occupant_sim.model.packing import TAB_A, TAB_B, TAB_C

# floor_derivative is a call, not inlined: the seat-mounted path (the common one) then
# compiles as it did without a seat, and the body's equations are not copied per call site
_COMPILED = compile_functions(equations, inlined=tuple(
    name for name in vars(equations) if name != 'floor_derivative'), error_model='numpy')
pulse_forces = _COMPILED.pulse_forces
has_seat = _COMPILED.has_seat
derivative_of = _COMPILED.derivative_of   # either topology: the compiled equations whole, as tested
body_derivative = _COMPILED.body_derivative   # also lane_kernels'


@njit(cache=True, error_model='numpy', inline='always')
def step_coefficients(method, dt):
    """The Runge-Kutta tableau of ``method`` for a step dt: (a10, a20, a21, a30, a31, a32,
    b0, b1, b2, b3) times dt and the stage times c1, c2 (fractions of dt)."""
    return (TAB_A[method, 1, 0] * dt, TAB_A[method, 2, 0] * dt, TAB_A[method, 2, 1] * dt,
            TAB_A[method, 3, 0] * dt, TAB_A[method, 3, 1] * dt, TAB_A[method, 3, 2] * dt,
            TAB_B[method, 0] * dt, TAB_B[method, 1] * dt, TAB_B[method, 2] * dt,
            TAB_B[method, 3] * dt, TAB_C[method, 1], TAB_C[method, 2])


def _steps(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out):
    """advance()'s steps; not compiled itself but copied once per topology (below), each
    copy with its own STATES (the state count) and DERIVATIVE (the topology's equations)."""
    n = (seat.shape[0] - 1) // 2
    a10, a20, a21, a30, a31, a32, b0, b1, b2, b3, c1, c2 = step_coefficients(method, dt)
    # the equations' layout, one lane: views by indexing, whose strides the compiler sees
    # (a reshape's come from a call it cannot see into)
    lane = w[:, :, np.newaxis]
    points = seat[:, np.newaxis]
    beats_per_step = heart_hz * dt
    p0, p1 = pulse_forces(q, phase0, heart_hz)
    DERIVATIVE(lane, 5, points, 0, p0, p1, q, anchor, 0, 1)
    for s in range(n):
        phase = phase0 + beats_per_step * s
        p0, p1 = pulse_forces(q, phase + beats_per_step * c1, heart_hz)
        for i in range(STATES):
            w[4, i] = w[5, i] + a10 * w[0, i]
        DERIVATIVE(lane, 4, points, 2 * s + 1, p0, p1, q, anchor, 1, 1)
        if c2 != c1:
            p0, p1 = pulse_forces(q, phase + beats_per_step * c2, heart_hz)
        for i in range(STATES):
            w[4, i] = w[5, i] + a20 * w[0, i] + a21 * w[1, i]
        DERIVATIVE(lane, 4, points, 2 * s + 1, p0, p1, q, anchor, 2, 1)
        p0, p1 = pulse_forces(q, phase + beats_per_step, heart_hz)
        for i in range(STATES):
            w[4, i] = w[5, i] + a30 * w[0, i] + a31 * w[1, i] + a32 * w[2, i]
        DERIVATIVE(lane, 4, points, 2 * s + 2, p0, p1, q, anchor, 3, 1)
        for i in range(STATES):
            w[5, i] += b0 * w[0, i] + b1 * w[1, i] + b2 * w[2, i] + b3 * w[3, i]
        DERIVATIVE(lane, 5, points, 2 * s + 2, p0, p1, q, anchor, 0, 1)
        if STATES == BODY_STATES:
            for i in range(acc_out.shape[1]):
                acc_out[s, i] = w[0, 6 + i] + seat[2 * s + 2]
        else:   # the bodies ride the pelvis; then the pelvis and the frame themselves
            pelvis = w[0, 14] + seat[2 * s + 2]
            for i in range(min(6, acc_out.shape[1])):
                acc_out[s, i] = w[0, 6 + i] + pelvis
            if acc_out.shape[1] == 8:
                acc_out[s, 6] = pelvis
                acc_out[s, 7] = w[0, 15] + seat[2 * s + 2]
        for i in range(disp_out.shape[1]):
            disp_out[s, i] = w[5, i]
    for i in range(STATES):
        if not (np.isfinite(w[5, i]) and np.isfinite(w[0, i])):
            return False
    return True


# the topology is chosen once a call, outside the step loop: a branch on it in every stage
# put the kernel beyond the 1.1x of a C loop it is held to (docs/performance.md)
BODY_STATES = WORK_SHAPE[1]
_body_steps = njit(nogil=True, error_model='numpy')(with_globals(
    _steps, STATES=BODY_STATES, DERIVATIVE=body_derivative))
_seat_steps = njit(nogil=True, error_model='numpy')(with_globals(
    _steps, STATES=SEAT_STATES, DERIVATIVE=_COMPILED.floor_derivative))


@njit(cache=True, nogil=True, error_model='numpy')
def advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out):
    """n = (len(seat) - 1) // 2 steps of dt from the state w[5] (updated in place).

    seat: seat acceleration at t, t + dt/2, ..., t + n dt. phase0: heart phase (beats) at t.
    Fills acc_out[:n] (absolute accelerations of the first acc_out.shape[1] bodies; with a
    seat under the pelvis, a w of integrators.SEAT_STATES columns, 8 columns are the bodies,
    the pelvis and the frame) and
    disp_out[:n] (the first disp_out.shape[1] state entries: 1 = the head's relative
    displacement, 6 = all, 12 = and relative velocities) at each step's end; leaves the
    derivative at the end in w[0] (its [6:] is y''). Returns whether the final state and
    derivative are finite (checked here: it costs the caller a numpy call).
    """
    if has_seat(q):
        return _seat_steps(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out)
    return _body_steps(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out)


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
