"""ModelParams flattened for the compiled kernels, and the layout they read it in.

Apart from kernels.py so that the ahead-of-time kernels (aot.py) can be fed without
importing numba.
"""

from typing import NamedTuple

import numpy as np

from seat_occupant_sim.model.friction import FRICTION_CODES
from seat_occupant_sim.model.integrators import METHOD_CODES, tableau_arrays
from seat_occupant_sim.model.params import PULSE_SHAPES, ModelParams, PulseForce, SeatParams
from seat_occupant_sim.model.topology import THORAX_ANCHORS

_TABLES = [tableau_arrays(m) for m in sorted(METHOD_CODES, key=METHOD_CODES.get)]
TAB_A = np.array([t[0] for t in _TABLES])
TAB_B = np.array([t[1] for t in _TABLES])
TAB_C = np.array([t[2] for t in _TABLES])
SHAPE_CODES = {name: code for code, name in enumerate(PULSE_SHAPES)}

# Layout of the parameter vector q. One array on purpose: each array argument costs reference
# counting on every inlined call, which tripled the step time when these were five arrays.
MASS = 0          # 6 masses, kg
COEF = 6          # 7 elements x (K1, K3, C1, C3)
FRICTION = 34     # law code, force N, v_eps m/s, stick_tau s
PULSE = 38        # 2 pulses x (enabled, body, period beats, duration beats, base N, N/Hz, shape)
PULSE_SIZE = 7
SEAT = 52         # the seat (input.mounting floor; all 0 without): on (1), pelvis mass kg,
#                   cushion (K1, K3, C1, C3), frame mass kg (0: no suspension), suspension
#                   (K1, K3, C1, C3), end stop K N/m, C N s/m, free travel m
SEAT_SIZE = 14
Q_SIZE = 66


def pulse_vector(pulse: PulseForce) -> tuple[float, ...]:
    """One pulse's PULSE_SIZE values in the layout of q."""
    return (float(pulse.enabled), pulse.body, pulse.period_beats, pulse.duration_beats,
            pulse.peak_base, pulse.peak_per_hz, SHAPE_CODES[pulse.shape])


def seat_vector(seat: SeatParams | None) -> tuple[float, ...]:
    """The seat's SEAT_SIZE values in the layout of q; zeros when the input is the seat."""
    if seat is None:
        return (0.0,) * SEAT_SIZE
    cushion = seat.cushion
    suspension = seat.suspension
    spring = ((suspension.k1, suspension.k3, suspension.c1, suspension.c3)
              if seat.suspended else (0.0,) * 4)
    return (1.0, seat.pelvis_mass, cushion.k1, cushion.k3, cushion.c1, cushion.c3,
            seat.frame_mass, *spring, seat.stop_k, seat.stop_c, seat.free_travel)


class Packed(NamedTuple):
    """ModelParams as the kernels read them."""

    q: np.ndarray      # (Q_SIZE,) float64, layout above
    anchor: int        # index into THORAX_ANCHORS: which topology (kernels.JOINS) applies


def pack(params: ModelParams) -> Packed:
    """Flatten a parameter set for the kernels."""
    f = params.friction
    pulses = [pulse_vector(p) for p in (params.heartbeat, params.diaphragm)]
    q = np.concatenate([params.masses,
                        np.ravel([(e.k1, e.k3, e.c1, e.c3) for e in params.elements]),
                        (FRICTION_CODES[f.model], f.force, f.v_eps, f.stick_tau),
                        np.ravel(pulses), seat_vector(params.seat)]).astype(np.float64)
    if q.size != Q_SIZE:
        raise AssertionError(f'parameter vector has {q.size} values, the layout {Q_SIZE}')
    return Packed(q, THORAX_ANCHORS.index(params.thorax_anchor))
