"""Predicted ride comfort of candidate seat motions: a planner's trajectories, rated in advance.

Each candidate (seat acceleration at the planner's rate) runs through its own copy of the
model, from rest or from a snapshot of a live model, all candidates in one compiled call
(prediction/batch_kernels.py). Acceleration ratios come from every substep; the ISO 2631-1
figures by the node's and the offline engine's rule (comfort/substep_comfort.py): the
substeps decimated to contract.COMFORT_ANALYSIS_RATE_HZ through the same anti-alias filter
(run per candidate inside the kernel), then the comfort meters. The weighting filters start
at rest at the candidate's first sample: the figures rate the candidate's window on its own.
Requests outside the contract's PREDICTION_* limits are refused with the reason, the same for
the service and the ``seat-occupant predict`` command.
"""

from dataclasses import dataclass
import math

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.digital import minimum_sample_rate
from seat_occupant_sim.comfort.metrics import ComfortFigures, ComfortMeterBank
from seat_occupant_sim.comfort.substep_comfort import COMFORT_BODIES, decimation_factor, Decimator
from seat_occupant_sim.model.forcing import heart_rate_hz
from seat_occupant_sim.model.integrators import METHOD_CODES, WORK_SHAPE
from seat_occupant_sim.model.packing import pack
from seat_occupant_sim.model.params import IntegrationParams, ModelParams
from seat_occupant_sim.model.simulator import SimState

COMFORT_LOCATIONS = contract.VERTICAL_LOCATIONS
_BODY_COLUMNS = np.array(COMFORT_BODIES)


class PredictionError(ValueError):
    """A request that cannot be predicted; the message says why."""


@dataclass(frozen=True)
class CandidateComfort:
    """One candidate's prediction. Ratios are NaN where the candidate's seat is still."""

    peak_ratio: np.ndarray      # (6,) peak |a_body| / peak |a_seat| over every substep
    rms_ratio: np.ndarray       # (6,) rms(a_body) / rms(a_seat) over every substep
    seat_peak_m_s2: float
    seat_rms_m_s2: float
    comfort: dict[str, ComfortFigures]   # by location: 'seat', 'head', 'torso'


@dataclass(frozen=True)
class Prediction:
    """Every candidate of one request, with what the figures are based on."""

    candidates: tuple[CandidateComfort, ...]
    weighting: str
    rate_hz: float              # the candidates' sample rate
    duration_s: float           # model time each candidate covers (whole substeps)
    steps: int                  # substeps of integration.dt per candidate
    analysis_rate_hz: float     # rate of the samples the comfort figures are computed from
    start_time_s: float         # model time of the start state (0 from rest)



def max_rate_hz(dt: float) -> float:
    """Fastest candidate rate: one sample per half substep, the model's input grid."""
    return 0.5 / dt


def check_request(seat: np.ndarray, rate_hz: float, weighting: str, dt: float) -> float:
    """Refuse a bad request with its reason; returns the duration each candidate covers, s.

    ``seat`` is (candidates, samples) seat acceleration in m/s², gravity-free.
    """
    c = contract
    if weighting not in c.PREDICTION_WEIGHTINGS:
        raise PredictionError(f'weighting {weighting!r} is not one for vertical seat motion; '
                              f'choose from {", ".join(c.PREDICTION_WEIGHTINGS)}')
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz)
            and c.PREDICTION_MIN_RATE_HZ <= rate_hz <= max_rate_hz(dt)):
        raise PredictionError(f'sample rate must be {c.PREDICTION_MIN_RATE_HZ:g} to '
                              f'{max_rate_hz(dt):g} Hz (two samples per model step '
                              f'integration.dt = {dt:g} s at most), got {rate_hz!r}')
    if analysis_rate_hz(dt) < minimum_sample_rate(weighting):
        raise PredictionError(f'integration.dt = {dt:g} s gives comfort samples at '
                              f'{analysis_rate_hz(dt):g} Hz, below the '
                              f'{minimum_sample_rate(weighting):g} Hz {weighting} needs')
    if seat.ndim != 2:
        raise PredictionError(f'seat motion must be (candidates, samples), got shape '
                              f'{seat.shape}')
    if seat.size == 0:
        raise PredictionError(f'no candidate seat motion given (shape {seat.shape})')
    candidates, samples = seat.shape
    if candidates > c.PREDICTION_MAX_CANDIDATES:
        raise PredictionError(f'{candidates} candidates; at most '
                              f'{c.PREDICTION_MAX_CANDIDATES} per request')
    duration = (samples - 1) / rate_hz
    if not c.PREDICTION_MIN_DURATION_S <= duration <= c.PREDICTION_MAX_DURATION_S:
        raise PredictionError(f'each candidate must cover {c.PREDICTION_MIN_DURATION_S:g} to '
                              f'{c.PREDICTION_MAX_DURATION_S:g} s; {samples} samples at '
                              f'{rate_hz:g} Hz cover {duration:g} s')
    if candidates * duration > c.PREDICTION_MAX_CANDIDATE_S:
        raise PredictionError(f'{candidates} candidates of {duration:g} s are '
                              f'{candidates * duration:g} s of model time, over the budget of '
                              f'{c.PREDICTION_MAX_CANDIDATE_S:g} s per request; send fewer or '
                              'shorter')
    finite = np.isfinite(seat)
    if not finite.all():
        first = np.argwhere(~finite)[0]
        raise PredictionError(f'candidate {first[0]} sample {first[1]} is not finite')
    worst = np.unravel_index(np.argmax(np.abs(seat)), seat.shape)
    if abs(seat[worst]) > c.MAX_ABS_ACCEL_M_S2:
        raise PredictionError(f'candidate {worst[0]} sample {worst[1]} is {seat[worst]:g} '
                              f'm/s^2, beyond the {c.MAX_ABS_ACCEL_M_S2:g} m/s^2 a seat can do '
                              '(gravity-free acceleration expected)')
    return duration


def analysis_rate_hz(dt: float) -> float:
    """The rate comfort is rated at: the substeps decimated as SubstepComfort does."""
    return 1.0 / (decimation_factor(1.0 / dt) * dt)


def anti_alias_sos(factor: int) -> np.ndarray:
    """SubstepComfort's anti-alias sections for ``factor`` (none: no filter, when 1)."""
    return Decimator(factor, 1).sos if factor > 1 else np.zeros((0, 6))


def heart_rate_of(state: SimState | None, params: ModelParams) -> float:
    """The rate the heartbeat and diaphragm pulses run at from ``state`` (Simulator's rule)."""
    if state is None or state.seat_hz is None:
        return params.heart_rate_bpm / 60.0
    return heart_rate_hz(state.seat_hz)


def as_candidates(seat) -> np.ndarray:
    """(candidates, samples) float array from one series or a sequence of equal-length ones."""
    try:
        array = np.asarray(seat, dtype=np.float64)
    except ValueError:
        raise PredictionError('the candidates differ in length (all must have as many '
                              'samples)') from None
    return array[np.newaxis] if array.ndim == 1 else array


def predict_comfort(seat, rate_hz: float, params: ModelParams,
                    integration: IntegrationParams,
                    weighting: str = contract.DEFAULT_WEIGHTING,
                    start: SimState | None = None) -> Prediction:
    """Predict each candidate's ARs and comfort; PredictionError for a request it refuses.

    ``seat``: (candidates, samples) or one series of seat acceleration, m/s², gravity-free,
    sample k at k / rate_hz. ``start``: a Simulator snapshot (``sim.state``) to start every
    candidate from, e.g. a live node's; None starts from rest at static equilibrium.
    """
    if params.seat is not None:
        raise PredictionError(f'prediction runs the occupant on the seat surface; the seat '
                              f'{params.seat.name} (input.mounting floor) is not modelled here '
                              'yet: predict with input.mounting seat')
    import numba  # on use: a node that is never asked does not load numba

    from seat_occupant_sim.prediction.batch_kernels import advance_candidates, lanes_per_group
    seat = np.ascontiguousarray(as_candidates(seat))
    dt = integration.dt
    duration = check_request(seat, rate_hz, weighting, dt)
    steps = math.floor(duration / dt + 1e-9)
    every = decimation_factor(1.0 / dt)
    count = seat.shape[0]
    x0 = np.zeros(WORK_SHAPE[1]) if start is None else np.array(start.x, dtype=np.float64)
    rows = np.empty((steps // every, count, len(COMFORT_LOCATIONS)))
    seat_stats, body_stats = np.empty((count, 2)), np.empty((count, 2, 6))
    finite = np.empty(count, dtype=np.bool_)
    packed = pack(params)
    advance_candidates(
        x0, seat, float(rate_hz) * dt, steps, every,
        0.0 if start is None else start.heart_phase_beats, heart_rate_of(start, params), dt,
        METHOD_CODES[integration.method], packed.q, packed.anchor, _BODY_COLUMNS,
        anti_alias_sos(every), lanes_per_group(count, numba.get_num_threads()), rows,
        seat_stats, body_stats, finite)
    if not finite.all():
        raise PredictionError('the model state went non-finite on candidate(s) '
                              f'{", ".join(map(str, np.flatnonzero(~finite)))}')
    analysis_rate = 1.0 / (every * dt)
    figures = _comfort(rows, weighting, analysis_rate)
    with np.errstate(divide='ignore', invalid='ignore'):
        peak = body_stats[:, 0] / seat_stats[:, 0, np.newaxis]
        rms = np.sqrt(body_stats[:, 1] / seat_stats[:, 1, np.newaxis])
    undefined = seat_stats[:, 0] == 0.0
    peak[undefined], rms[undefined] = math.nan, math.nan
    candidates = tuple(
        CandidateComfort(peak[c], rms[c], float(seat_stats[c, 0]),
                         math.sqrt(seat_stats[c, 1] / steps),
                         dict(zip(COMFORT_LOCATIONS, figures[3 * c:3 * c + 3])))
        for c in range(count))
    return Prediction(candidates, weighting, float(rate_hz), steps * dt, steps, analysis_rate,
                      0.0 if start is None else start.time)


def _comfort(rows: np.ndarray, weighting: str, fs: float) -> tuple[ComfortFigures, ...]:
    """Figures of seat, head and torso of every candidate from its decimated rows
    (blocks, candidates, locations), in that order."""
    blocks, count, locations = rows.shape
    bank = ComfortMeterBank(weighting, fs, count * locations)
    bank.update(rows.reshape(blocks, -1))
    return tuple(bank.figures())
