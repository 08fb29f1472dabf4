"""Fixed-step four-stage Runge-Kutta schemes: classical RK4 and Runge-Kutta-Gill (the paper's).

Both evaluate at t, t + h/2, t + h/2, t + h, which is why a step needs the seat acceleration at
three points and n steps need 2n + 1. Gill's coefficients were chosen in 1951 to save storage
and round-off on early machines; here they are written as a Butcher tableau, which gives the
same steps. The compiled kernels use the same tables.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

_R = math.sqrt(0.5)


@dataclass(frozen=True)
class Tableau:
    """Explicit Runge-Kutta coefficients: stage k uses x + h * sum_j a[k][j] k_j at t + c[k] h."""

    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    c: tuple[float, ...]


TABLEAUX = {
    'rk4': Tableau(a=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
                   b=(1 / 6, 1 / 3, 1 / 3, 1 / 6), c=(0.0, 0.5, 0.5, 1.0)),
    'rkgill': Tableau(a=((), (0.5,), (_R - 0.5, 1.0 - _R), (0.0, -_R, 1.0 + _R)),
                      b=(1 / 6, (1.0 - _R) / 3, (1.0 + _R) / 3, 1 / 6), c=(0.0, 0.5, 0.5, 1.0)),
}
METHOD_CODES = {'rk4': 0, 'rkgill': 1}
WORK_SHAPE = (6, 12)
"""Workspace of a stepping model: rows 0-3 the stage derivatives k1..k4 (row 0 ends as the
derivative at the end of the last step, so its [6:] is y''), row 4 a stage state, row 5 the
state y_0..y_5, y'_0..y'_5."""
SEAT_STATES = 16
"""States with a seat under the pelvis (input.mounting floor): the body's 12, then the
pelvis's and the suspended frame's displacements from rest relative to the floor (u_p, u_f)
and their velocities; a workspace (6, SEAT_STATES)."""
STATE_ROW = 5


def rk_step(method: str, f: Callable[[Sequence[float], int], list[float]], x: Sequence[float],
            h: float, k1: Sequence[float] | None = None) -> list[float]:
    """One step of size h; f(x, stage) gives dx/dt at stage 0..3 (times t + c[stage] h).

    k1, when given, is f(x, 0) already known (the derivative at the end of the previous step).
    """
    tableau = TABLEAUX[method]
    ks = [list(k1) if k1 is not None else f(x, 0)]
    for stage in range(1, 4):
        xs = list(x)
        for a, k in zip(tableau.a[stage], ks):
            xs = [xi + h * a * ki for xi, ki in zip(xs, k)]
        ks.append(f(xs, stage))
    out = list(x)
    for b, k in zip(tableau.b, ks):
        out = [xi + h * b * ki for xi, ki in zip(out, k)]
    return out


def tableau_arrays(method: str):
    """(a as a 4x4 nested tuple, b, c) for the compiled kernels."""
    tableau = TABLEAUX[method]
    a = tuple(tuple(row) + (0.0,) * (4 - len(row)) for row in tableau.a)
    return a, tableau.b, tableau.c
