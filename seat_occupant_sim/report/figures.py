"""The numbers behind the report's figures, shared by the HTML page and the PNG.

The model's curve is its linearisation about equilibrium (model.linear.linearised_response:
friction stuck, cubic terms dropped): the small-motion answer, exact for a linear preset.

Axis ranges are chosen here, once for both: on a drive whose seat has no energy over part of
the band, H1 there divides noise by nearly nothing (|H| of tens), and the running ratios open
with a spike while their window fills; left to autoscale, either flattens what the plot is for.
Those points stay drawn (faint, or in a marked start-up span) but do not set the scale.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seat_occupant_sim.model import BODY_NAMES
from seat_occupant_sim.model.iso5982 import band_frequencies, seat_to_head
from seat_occupant_sim.model.linear import floor_response, linearised_response
from seat_occupant_sim.report.drive import HEAD, Drive
from seat_occupant_sim.report.transmissibility import NotMeasurable, Transmissibility, measure

SIGNALS = ('seat', *BODY_NAMES)
COLOURS = ('#444444', '#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b')
COHERENCE_TRUSTED = 0.8     # above this the H1 points are drawn solid, below faint
HEADROOM = 1.1              # axis top: this much above the largest value that sets the scale


@dataclass(frozen=True)
class ReferenceCurves:
    frequency_hz: np.ndarray
    iso5982: np.ndarray          # |H| of ISO 5982:2001 seated seat-to-head
    model_head: np.ndarray       # |AR| of the linearised model's head
    model_seat: np.ndarray | None = None   # with a seat: |seat surface / floor|, linearised


def reference_curves(drive: Drive) -> ReferenceCurves:
    f = band_frequencies()
    seat = None if drive.params.seat is None else np.abs(floor_response(drive.params, f)[:, 6])
    return ReferenceCurves(f, np.abs(seat_to_head(f)),
                           np.abs(linearised_response(drive.params, f)[:, HEAD]), seat)


def transmissibility_range(curves: ReferenceCurves, *measured: Transmissibility | None
                           ) -> tuple[float, float]:
    """|H| axis: from 0 to the largest of the coherent H1 points and the model and ISO curves."""
    tops = [curves.iso5982.max(), curves.model_head.max()]
    if curves.model_seat is not None:
        tops.append(curves.model_seat.max())
    for estimate in measured:
        if estimate is not None:
            trusted = estimate.coherence >= COHERENCE_TRUSTED
            tops += list(np.abs(estimate.h1[trusted]))
    return 0.0, HEADROOM * float(max(tops))


def beyond_axis_note(measured: Transmissibility, top: float) -> str:
    """', N above the axis' for the (incoherent) points the range leaves out, else ''."""
    hidden = int(np.count_nonzero(np.abs(measured.h1) > top))
    return f', {hidden} above the axis' if hidden else ''


@dataclass(frozen=True)
class RunningRatioView:
    """The running peak ARs as drawn: times on the acceleration plot's axis, the start-up span
    (the ratio window still filling) and the AR axis range set by the readings after it."""

    times_s: np.ndarray
    peaks: np.ndarray            # (n, 6) per envelope bin, the bin's highest reading
    startup_end_s: float
    y_range: tuple[float, float]


def running_ratio_view(drive: Drive) -> RunningRatioView:
    """The start-up ends one ratio window after the first sample; the readings from then on
    set the range (all of them on a drive shorter than a window)."""
    tap = drive.tap
    times = tap.peaks.times_s() + tap.peak_time_offset_s
    startup_end = tap.sampler.ratios.window_s - tap.peak_time_offset_s
    bin_start = tap.peaks.index * tap.peaks.width * 1e-9
    steady = tap.peaks.high[bin_start >= startup_end]
    shown = steady if np.isfinite(steady).any() else tap.peaks.high
    top = float(np.nanmax(shown)) if np.isfinite(shown).any() else 1.0
    return RunningRatioView(times, tap.peaks.high, tap.sampler.ratios.window_s,
                            (0.0, HEADROOM * max(top, 1.0)))


def measured_transmissibility(drive: Drive) -> Transmissibility | str:
    """H1 of the drive (head over seat), or the reason there is none."""
    seat, head = drive.tap.series()
    return _measured(drive, seat, head)


def measured_seat_transmissibility(drive: Drive) -> Transmissibility | str | None:
    """With a seat under the pelvis, H1 of the seat surface over the floor, or the reason
    there is none; None without a seat."""
    floor = drive.tap.floor_series()
    if floor is None:
        return None
    return _measured(drive, floor, drive.tap.series()[0])


def _measured(drive: Drive, x: np.ndarray, y: np.ndarray) -> Transmissibility | str:
    if drive.sample_rate_hz is None:
        return 'too few samples to know the sample rate'
    try:
        return measure(x, y, drive.sample_rate_hz)
    except NotMeasurable as reason:
        return str(reason)


def comfort_rows(drive: Drive) -> list[dict]:
    """One row per location and weighting: the figures, the Annex C class and what ISO 2631-1
    (6.2.1, 6.3.3) says must be reported besides a_w."""
    report = drive.summary.comfort
    if report is None:
        return []
    rows = []
    for location, figures in report.locations.items():
        for weighting, fig in figures.figures.items():
            needed = []
            if fig.crest_factor_high:
                needed.append('crest factor > 9: the basic method may underestimate')
            if fig.mtvv_needed:
                needed.append('MTVV/a_w > 1.5: report MTVV')
            if fig.vdv_needed:
                needed.append('VDV ratio > 1.75: report VDV')
            rows.append({'location': location, 'weighting': weighting, 'a_w': fig.a_w,
                         'mtvv': fig.mtvv, 'vdv': fig.vdv, 'crest': fig.crest_factor,
                         'mtvv_ratio': fig.mtvv_ratio, 'vdv_ratio': fig.vdv_ratio,
                         'comfort': fig.comfort_text or '-',
                         'needed': '; '.join(needed) or 'a_w suffices (basic method)'})
    return rows
