"""The active forces: heart rate law (paper eq. 15) and the heartbeat and diaphragm pulses.

Both forces are clocked by one phase counted in heartbeats, so the diaphragm (one pulse every
two beats) stays locked to the heart and a change of heart rate never makes a pulse jump.
"""

import math

from seat_occupant_sim.model.params import PULSE_SHAPES, PulseForce

PHASE_WRAP_BEATS = 2.0
"""The heart phase is kept modulo two beats: the longest pulse period (the diaphragm's)."""


def heart_rate_hz(seat_hz: float) -> float:
    """Heart rate f4 (Hz) for a sinusoidal seat motion at f7 = seat_hz (paper eq. 15)."""
    if not math.isfinite(seat_hz) or seat_hz < 0.0:
        raise ValueError(f'seat frequency must be a finite number >= 0 Hz, got {seat_hz!r}')
    if seat_hz <= 10.0:
        return (2.5 * seat_hz + 75.0) / 60.0
    if seat_hz <= 15.0:
        return (-4.0 * seat_hz + 140.0) / 60.0
    return 1.33


def pulse_shape(shape: str, s: float) -> float:
    """Unit pulse of the given shape at s in [0, 1) of its duration."""
    if shape == 'half_sine':
        return math.sin(math.pi * s)
    if shape == 'haversine':
        return math.sin(math.pi * s) ** 2
    if shape == 'triangle':
        return 1.0 - abs(2.0 * s - 1.0)
    if shape == 'rectangle':
        return 1.0
    raise ValueError(f'pulse shape must be one of {PULSE_SHAPES}, got {shape!r}')


def pulse_force(pulse: PulseForce, heart_phase_beats: float, heart_hz: float) -> float:
    """Force (N, upward) of a pulse at a heart phase counted in beats since its clock started."""
    if not pulse.enabled:
        return 0.0
    beats_into_period = heart_phase_beats % pulse.period_beats
    if beats_into_period >= pulse.duration_beats:
        return 0.0
    return pulse.peak(heart_hz) * pulse_shape(pulse.shape,
                                              beats_into_period / pulse.duration_beats)
