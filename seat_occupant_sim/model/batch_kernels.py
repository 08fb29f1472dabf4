"""Several candidate seat motions through copies of one model state at once (numba).

For comfort prediction: each candidate is a seat acceleration series at its own (the
planner's) rate; the model steps at its dt with the seat interpolated linearly between
samples, as the node does with topic input. The candidates run in parallel (``prange``) and
the kernel releases the GIL, so a live node's stepping thread is not held up by it. Each
candidate reuses kernels.advance chunk by chunk: the same equations and results as one long
call, with small buffers instead of every substep's output. The comfort rows (seat, head,
torso) go through the anti-alias filter of comfort/substep_comfort.py's Decimator (the same
compiled sosfilt) substep by substep, and every ``every``-th is kept: what Decimator gives
from all the substep rows, without storing them, in parallel over the candidates.
"""

import numpy as np
from numba import njit, prange

from seat_occupant_sim.comfort.filter_kernels import sosfilt
from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS
from seat_occupant_sim.model.kernels import advance

#: Substeps per call of kernels.advance (0.1 s at 1e-4 s): short calls cost an extra
#: derivative and set-up each (blocks of 10 substeps made a candidate 1.5x a plain run).
CHUNK_STEPS = 1000


@njit(cache=True, nogil=True, parallel=True, error_model='numpy')
def advance_candidates(work, seat, samples_per_step, n_steps, every, phase0, heart_hz, dt,
                       method, q, anchor, bodies, sos, zi, rows_out, seat_stats, body_stats,
                       finite):
    """Run each candidate c from the state in work[c, 5] for n_steps steps of dt.

    seat: (C, N) samples, sample k at time k / rate, so samples_per_step = rate * dt; the
    seat acceleration at a substep point is interpolated between the samples around it.
    Fills, per candidate: rows_out (C, M, 1 + len(bodies)), the seat and the absolute
    accelerations of ``bodies`` at each step's end low-passed by ``sos`` (sections, 6; none
    for no filter) from and into the state zi (C, sections, 2, 1 + len(bodies)), at the end
    of every ``every``-th step (M = n_steps // every); seat_stats
    (C, 2) and body_stats (C, 2, 6), max |a| and the sum of a² over every step's end (for
    peak and RMS ratios at the substep rate); finite (C,), whether the state stayed finite.
    work[c] is left at the end state.
    """
    candidates = seat.shape[0]
    last = seat.shape[1] - 2
    half = 0.5 * samples_per_step
    chunk = every * max(1, CHUNK_STEPS // every)   # whole groups of ``every`` per call
    for c in prange(candidates):
        w = work[c]
        points = np.empty(2 * chunk + 1)
        acc = np.empty((chunk, 6))
        rows = np.empty((chunk, 1 + bodies.shape[0]))
        low = np.empty((chunk, 1 + bodies.shape[0]))
        disp = np.empty((chunk, 0))
        seat_stats[c, :] = 0.0
        body_stats[c, :, :] = 0.0
        ok = True
        done = 0
        block = 0
        while done < n_steps and ok:
            steps = min(chunk, n_steps - done)
            for h in range(2 * steps + 1):
                x = (2 * done + h) * half
                k = min(int(x), last)
                points[h] = seat[c, k] + (x - k) * (seat[c, k + 1] - seat[c, k])
            phase = (phase0 + heart_hz * dt * done) % PHASE_WRAP_BEATS
            ok = advance(w, points[:2 * steps + 1], phase, heart_hz, dt, method, q, anchor,
                         acc, disp)
            for s in range(steps):
                a_seat = points[2 * s + 2]
                seat_stats[c, 0] = max(seat_stats[c, 0], abs(a_seat))
                seat_stats[c, 1] += a_seat * a_seat
                for i in range(6):
                    body_stats[c, 0, i] = max(body_stats[c, 0, i], abs(acc[s, i]))
                    body_stats[c, 1, i] += acc[s, i] * acc[s, i]
                rows[s, 0] = a_seat
                for j in range(bodies.shape[0]):
                    rows[s, 1 + j] = acc[s, bodies[j]]
            sosfilt(sos, rows[:steps], zi[c], low[:steps])
            for g in range(steps // every):
                rows_out[c, block, :] = low[(g + 1) * every - 1]
                block += 1
            done += steps
        finite[c] = ok
