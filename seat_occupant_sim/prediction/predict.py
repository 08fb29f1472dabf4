"""Predicted ride comfort of candidate seat motions: a planner's trajectories, rated in advance.

Each candidate (seat acceleration at the planner's rate) runs through its own copy of the
model, from rest or from a snapshot of a live model, all candidates in one compiled call
(model/batch_kernels.py). Acceleration ratios come from every substep; the ISO 2631-1
figures from the substeps at the analysis rate contract.analysis_decimation picks, through
the comfort package's meters (the same code as the node's and the comfort command's). The
weighting filters start at rest at the candidate's first sample: the figures rate the
candidate's window on its own.
"""

from dataclasses import dataclass
import math

import numpy as np

from seat_occupant_sim.comfort.metrics import ComfortFigures, ComfortMeterBank
from seat_occupant_sim.model.forcing import heart_rate_hz
from seat_occupant_sim.model.integrators import METHOD_CODES, STATE_ROW, WORK_SHAPE
from seat_occupant_sim.model.packing import pack
from seat_occupant_sim.model.params import IntegrationParams, ModelParams
from seat_occupant_sim.model.simulator import SimState
from seat_occupant_sim.model.topology import BODY_NAMES
from seat_occupant_sim.prediction.contract import (analysis_decimation, check_request,
                                                   PredictionError)

COMFORT_LOCATIONS = ('seat', 'head', 'torso')
_BODY_COLUMNS = [BODY_NAMES.index(name) for name in COMFORT_LOCATIONS[1:]]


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
                    integration: IntegrationParams, weighting: str = 'Wk',
                    start: SimState | None = None) -> Prediction:
    """Predict each candidate's ARs and comfort; PredictionError for a request it refuses.

    ``seat``: (candidates, samples) or one series of seat acceleration, m/s², gravity-free,
    sample k at k / rate_hz. ``start``: a Simulator snapshot (``sim.state``) to start every
    candidate from, e.g. a live node's; None starts from rest at static equilibrium.
    """
    from seat_occupant_sim.model.batch_kernels import advance_candidates  # numba on use
    seat = np.ascontiguousarray(as_candidates(seat))
    dt = integration.dt
    duration = check_request(seat, rate_hz, weighting, dt)
    steps = math.floor(duration / dt + 1e-9)
    every = analysis_decimation(weighting, dt, float(rate_hz))
    count = seat.shape[0]
    blocks = steps // every
    work = np.zeros((count,) + WORK_SHAPE)
    if start is not None:
        work[:, STATE_ROW] = start.x
    seat_out, body_out = np.zeros((count, blocks)), np.zeros((count, blocks, 6))
    seat_stats, body_stats = np.zeros((count, 2)), np.zeros((count, 2, 6))
    finite = np.zeros(count, dtype=np.bool_)
    packed = pack(params)
    advance_candidates(work, seat, float(rate_hz) * dt, steps, every,
                       0.0 if start is None else start.heart_phase_beats,
                       heart_rate_of(start, params), dt, METHOD_CODES[integration.method],
                       packed.q, packed.anchor, seat_out, body_out, seat_stats, body_stats,
                       finite)
    if not finite.all():
        raise PredictionError('the model state went non-finite on candidate(s) '
                              f'{", ".join(map(str, np.flatnonzero(~finite)))}')
    analysis_rate = 1.0 / (every * dt)
    figures = _comfort(seat_out, body_out, weighting, analysis_rate)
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


def _comfort(seat_out: np.ndarray, body_out: np.ndarray, weighting: str,
             fs: float) -> tuple[ComfortFigures, ...]:
    """Figures of seat, head and torso of every candidate, all channels in one meter bank."""
    count, blocks = seat_out.shape
    channels = np.empty((blocks, count, len(COMFORT_LOCATIONS)))
    channels[:, :, 0] = seat_out.T
    channels[:, :, 1:] = body_out[:, :, _BODY_COLUMNS].transpose(1, 0, 2)
    bank = ComfortMeterBank(weighting, fs, count * len(COMFORT_LOCATIONS))
    bank.update(channels.reshape(blocks, -1))
    return bank.figures()
