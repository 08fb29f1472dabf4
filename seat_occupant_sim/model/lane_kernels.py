"""The lane kernel (numba): kernels.advance for several models at once, in lockstep, one
candidate per lane.

Why: a comfort prediction steps many candidates through copies of one model. Stepped one
after another, each RK stage is a short chain of dependent scalar operations and the heart
pulses are evaluated again for every candidate. In lockstep, each operation of the equations
runs over a row of lanes (arrays (12, lanes), lanes innermost), which the compiler turns
into SIMD loops, and the pulse forces, the same for every lane (one heart phase), are
evaluated once.

The equations are equations.py's, compiled inlined as for kernels.advance (so the joins and
the workspace rows are constants, and the compiler can tell the rows written from those read,
which it must to vectorise) with ``lanes`` the number of candidates; the operations and
their order are kernels.advance's, so every lane's results are kernels.advance's bit for bit
(test/test_lane_kernels.py checks it for each friction law and topology). The lanes carry
the occupant on the seat surface only (12 states a lane, no seat under the pelvis): the
prediction refuses a seat (prediction/predict.py).
"""

from numba import njit

from seat_occupant_sim.model.kernels import body_derivative, pulse_forces, step_coefficients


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
    body_derivative(w, 5, seat, 0, p0, p1, q, anchor, 0, lanes)
    for s in range(n):
        phase = phase0 + beats_per_step * s
        p0, p1 = pulse_forces(q, phase + beats_per_step * c1, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a10 * k0[i, c]
        body_derivative(w, 4, seat, 2 * s + 1, p0, p1, q, anchor, 1, lanes)
        if c2 != c1:
            p0, p1 = pulse_forces(q, phase + beats_per_step * c2, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a20 * k0[i, c] + a21 * k1[i, c]
        body_derivative(w, 4, seat, 2 * s + 1, p0, p1, q, anchor, 2, lanes)
        p0, p1 = pulse_forces(q, phase + beats_per_step, heart_hz)
        for i in range(12):
            for c in range(lanes):
                stage[i, c] = y[i, c] + a30 * k0[i, c] + a31 * k1[i, c] + a32 * k2[i, c]
        body_derivative(w, 4, seat, 2 * s + 2, p0, p1, q, anchor, 3, lanes)
        for i in range(12):
            for c in range(lanes):
                y[i, c] += b0 * k0[i, c] + b1 * k1[i, c] + b2 * k2[i, c] + b3 * k3[i, c]
        body_derivative(w, 5, seat, 2 * s + 2, p0, p1, q, anchor, 0, lanes)
        for i in range(acc_out.shape[1]):
            for c in range(lanes):
                acc_out[s, i, c] = k0[6 + i, c] + seat[2 * s + 2, c]
