"""What a comfort prediction accepts, and the rate its comfort figures are computed at.

One place for the service and the ``seat-occupant predict`` command: both refuse the same
requests with the same reasons (PredictionError, a ValueError).
"""

import functools
import math

import numpy as np

from seat_occupant_sim.comfort.digital import filter_error, minimum_sample_rate
from seat_occupant_sim.comfort.report import ACCURACY_WARNING
from seat_occupant_sim.seat_motion.sample_gate import DEFAULT_MAX_ABS_ACCEL_M_S2

#: Weightings for vertical seat motion: comfort (Wk), rail vehicles (Wb), motion sickness (Wf).
WEIGHTINGS = ('Wk', 'Wb', 'Wf')
MIN_RATE_HZ = 1.0
MIN_DURATION_S = 0.1
MAX_DURATION_S = 120.0
MAX_CANDIDATES = 256
#: Model time of all candidates of one request together (candidates x duration). It bounds the
#: compute time: 32 candidates of 10 s are the benchmark's 0.3 s case; twice that is allowed.
MAX_CANDIDATE_SECONDS = 640.0
MAX_ABS_ACCEL_M_S2 = DEFAULT_MAX_ABS_ACCEL_M_S2


class PredictionError(ValueError):
    """A request that cannot be predicted; the message says why."""


def max_rate_hz(dt: float) -> float:
    """Fastest candidate rate: one sample per half substep, the model's input grid."""
    return 0.5 / dt


def check_request(seat: np.ndarray, rate_hz: float, weighting: str, dt: float) -> float:
    """Refuse a bad request with its reason; returns the duration each candidate covers, s.

    ``seat`` is (candidates, samples) seat acceleration in m/s², gravity-free.
    """
    if weighting not in WEIGHTINGS:
        raise PredictionError(f'weighting {weighting!r} is not one for vertical seat motion; '
                              f'choose from {", ".join(WEIGHTINGS)}')
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz)
            and MIN_RATE_HZ <= rate_hz <= max_rate_hz(dt)):
        raise PredictionError(f'sample rate must be {MIN_RATE_HZ:g} to {max_rate_hz(dt):g} Hz '
                              f'(two samples per model step integration.dt = {dt:g} s at '
                              f'most), got {rate_hz!r}')
    if seat.ndim != 2:
        raise PredictionError(f'seat motion must be (candidates, samples), got shape '
                              f'{seat.shape}')
    if seat.size == 0:
        raise PredictionError(f'no candidate seat motion given (shape {seat.shape})')
    candidates, samples = seat.shape
    if candidates > MAX_CANDIDATES:
        raise PredictionError(f'{candidates} candidates; at most {MAX_CANDIDATES} per request')
    duration = (samples - 1) / rate_hz
    if not MIN_DURATION_S <= duration <= MAX_DURATION_S:
        raise PredictionError(f'each candidate must cover {MIN_DURATION_S:g} to '
                              f'{MAX_DURATION_S:g} s; {samples} samples at {rate_hz:g} Hz cover '
                              f'{duration:g} s')
    if candidates * duration > MAX_CANDIDATE_SECONDS:
        raise PredictionError(f'{candidates} candidates of {duration:g} s are '
                              f'{candidates * duration:g} s of model time, over the budget of '
                              f'{MAX_CANDIDATE_SECONDS:g} s per request; send fewer or shorter')
    finite = np.isfinite(seat)
    if not finite.all():
        first = np.argwhere(~finite)[0]
        raise PredictionError(f'candidate {first[0]} sample {first[1]} is not finite')
    worst = np.unravel_index(np.argmax(np.abs(seat)), seat.shape)
    if abs(seat[worst]) > MAX_ABS_ACCEL_M_S2:
        raise PredictionError(f'candidate {worst[0]} sample {worst[1]} is {seat[worst]:g} '
                              f'm/s^2, beyond the {MAX_ABS_ACCEL_M_S2:g} m/s^2 a seat can do '
                              '(gravity-free acceleration expected)')
    return duration


@functools.cache
def analysis_decimation(weighting: str, dt: float, rate_hz: float) -> int:
    """Substeps per comfort sample: the slowest analysis rate 1 / (k dt) that is fit to rate.

    Fit: at least the candidates' own rate (the body responds to what they contain) and the
    weighting's minimum, and fast enough that the digital weighting is within the comfort
    report's ACCURACY_WARNING of the analogue one (Wk: about 1 kHz, where at 250 Hz it is 26 %
    off near 80 Hz). Point samples of the substeps: the model's output has next to nothing
    above the candidates' band, so there is nothing to alias.
    """
    slowest = max(rate_hz, minimum_sample_rate(weighting))
    k = max(1, math.floor(1.0 / (slowest * dt) + 1e-9))
    while k > 1 and filter_error(weighting, 1.0 / (k * dt))[0] > ACCURACY_WARNING:
        k -= 1
    return k
