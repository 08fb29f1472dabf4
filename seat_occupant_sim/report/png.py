"""The drive report's main figures as one static PNG (matplotlib), for documents and issues."""

from __future__ import annotations

from pathlib import Path

from seat_occupant_sim.model import BODY_NAMES
from seat_occupant_sim.report.drive import Drive
from seat_occupant_sim.report.figures import (COHERENCE_TRUSTED, COLOURS, SIGNALS,
                                              comfort_rows, measured_seat_transmissibility,
                                              measured_transmissibility, beyond_axis_note,
                                              reference_curves,
                                              running_ratio_view, transmissibility_range)

PEAKS_TITLE = 'running peak AR'
TRANSMISSIBILITY_TITLE = 'seat-to-head transmissibility'


def write_png(drive: Drive, path: str | Path, title: str) -> None:
    """The figure of report_figure, saved."""
    report_figure(drive, title).savefig(path, dpi=100)


def report_figure(drive: Drive, title: str):
    """Accelerations (envelopes), running peak ARs, ride comfort, transmissibility with its
    coherence (and with a seat under the pelvis the floor-to-seat H1 and the model's seat, as
    the page draws them), as one matplotlib Figure (the axes titles start with PEAKS_TITLE
    and TRANSMISSIBILITY_TITLE)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.figure import Figure

    figure = Figure(figsize=(12, 9), layout='constrained')
    figure.suptitle(title)
    grid = figure.add_gridspec(3, 2, height_ratios=(1, 1, 0.45))
    accel = figure.add_subplot(grid[0, :])
    env = drive.tap.accel
    t = env.times_s()
    for i in (0, 1 + BODY_NAMES.index('head'), 1 + BODY_NAMES.index('torso')):
        accel.fill_between(t, env.low[:, i], env.high[:, i], color=COLOURS[i], alpha=0.5,
                           linewidth=0.5, label=SIGNALS[i])
    accel.set(xlabel='time since the first sample (s)', ylabel='acceleration (m/s²)',
              title='min/max envelope')
    accel.legend(loc='upper right')
    peaks = figure.add_subplot(grid[1, 0])
    view = running_ratio_view(drive)
    for i, name in enumerate(BODY_NAMES):
        peaks.plot(view.times_s, view.peaks[:, i], color=COLOURS[i + 1], label=name)
    peaks.axvspan(0.0, view.startup_end_s, color='0.85', label='start-up: window filling')
    peaks.axhline(1.0, color='0.6', linewidth=0.8)
    peaks.set(xlabel='time (s)', ylabel='running peak AR', ylim=view.y_range,
              title=f'{PEAKS_TITLE} ({drive.tap.sampler.ratios.window_s:g} s window)')
    peaks.legend(ncols=2, fontsize='small')
    trans = figure.add_subplot(grid[1, 1])
    coherence = figure.add_subplot(grid[2, 1], sharex=trans)
    curves = reference_curves(drive)
    measured, seat = measured_transmissibility(drive), measured_seat_transmissibility(drive)
    estimates = [(e, ratio, colour, marker) for e, ratio, colour, marker in (
        (measured, 'head / seat', COLOURS[1], '.'), (seat, 'seat / floor', COLOURS[2], 's'))
        if e is not None]
    y_range = transmissibility_range(curves, *(None if isinstance(e, str) else e
                                               for e, *_ in estimates))
    for row, (estimate, ratio, colour, marker) in enumerate(estimates):
        if isinstance(estimate, str):
            trans.text(0.5, 0.9 - 0.08 * row, f'{ratio} not measured: {estimate}',
                       transform=trans.transAxes, ha='center', wrap=True, color='#a00')
            continue
        ok = estimate.coherence >= COHERENCE_TRUSTED
        trans.plot(estimate.frequency_hz[ok], abs(estimate.h1[ok]), marker, markersize=4,
                   color=colour, label=f'measured H1 ({ratio})')
        trans.plot(estimate.frequency_hz[~ok], abs(estimate.h1[~ok]), marker, markersize=4,
                   color=colour, alpha=0.25, label=f'H1 ({ratio}), coherence < '
                   f'{COHERENCE_TRUSTED:g}' + beyond_axis_note(estimate, y_range[1]))
        coherence.plot(estimate.frequency_hz, estimate.coherence, color=colour)
    if curves.model_seat is not None:
        trans.plot(curves.frequency_hz, curves.model_seat, color=COLOURS[2], linewidth=2,
                   label=f'model seat {drive.params.seat.name} / floor, linearised')
    trans.plot(curves.frequency_hz, curves.model_head, color=COLOURS[4], linewidth=2,
               label=f'model {drive.params.name}, linearised')
    trans.plot(curves.frequency_hz, curves.iso5982, 'k--', linewidth=2,
               label='ISO 5982:2001 seated')
    trans.set(xscale='log', xlim=(0.5, 20.0), ylim=y_range,
              ylabel='|head / seat|' + ('' if curves.model_seat is None else ', |seat / floor|'),
              title=TRANSMISSIBILITY_TITLE + ('' if curves.model_seat is None
                                              else ' and floor-to-seat'))
    trans.legend(fontsize='small')
    coherence.set(xlabel='frequency (Hz)', ylabel='coherence', ylim=(0, 1.05))
    table = figure.add_subplot(grid[2, 0])
    table.axis('off')
    rows = [[r['location'], r['weighting'], f'{r["a_w"]:.3f}', f'{r["vdv"]:.3f}', r['comfort']]
            for r in comfort_rows(drive)]
    if rows:
        table.table(cellText=rows, colLabels=['location', 'weighting', 'a_w m/s²',
                                              'VDV m/s^1.75', 'ISO 2631-1 Annex C'],
                    loc='center', colWidths=(0.14, 0.14, 0.14, 0.16, 0.42))
    else:
        table.text(0.5, 0.5, 'no ride comfort figures for this drive', ha='center')
    for axes in (accel, peaks, trans, coherence):
        axes.grid(True, alpha=0.4)
    return figure
