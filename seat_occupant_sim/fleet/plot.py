"""The fleet at a glance: head against seat comfort for every log, and the head peak AR spread."""

from __future__ import annotations

import math
from pathlib import Path

from seat_occupant_sim.fleet.table import comfort_column

HEAD_A_W = comfort_column('head', 'Wk', 'a_w')
SEAT_A_W = comfort_column('seat', 'Wk', 'a_w')


def plot_fleet(rows: list[dict], path: Path) -> int:
    """Write the PNG; returns how many logs it shows (rated logs with both figures)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.figure import Figure

    rated = [r for r in rows if r['status'] == 'ok']
    pairs = [(r[SEAT_A_W], r[HEAD_A_W]) for r in rated
             if _finite(r[SEAT_A_W]) and _finite(r[HEAD_A_W])]
    peaks = [r['head_peak_ar'] for r in rated if _finite(r['head_peak_ar'])]
    fig = Figure(figsize=(11, 4.8), layout='constrained')
    scatter, histogram = fig.subplots(1, 2)
    if pairs:
        seat, head = zip(*pairs)
        scatter.scatter(seat, head, s=14, alpha=0.7)
        top = max(max(seat), max(head)) * 1.05
        scatter.plot([0, top], [0, top], color='0.6', linewidth=0.8, label='head = seat')
        scatter.set_xlim(0, top)
        scatter.set_ylim(0, top)
        scatter.legend(loc='upper left')
    scatter.set_xlabel('seat a_w (m/s², Wk)')
    scatter.set_ylabel('head a_w (m/s², Wk)')
    scatter.set_title(f'ride comfort, {len(pairs)} logs')
    scatter.grid(True, alpha=0.4)
    if peaks:
        histogram.hist(peaks, bins=min(30, max(5, int(math.sqrt(len(peaks))) * 2)))
        histogram.axvline(1.0, color='0.6', linewidth=0.8)
    histogram.set_xlabel('head peak acceleration ratio (whole log)')
    histogram.set_ylabel('logs')
    histogram.set_title(f'head peak AR, {len(peaks)} logs')
    histogram.grid(True, alpha=0.4)
    failed = len(rows) - len(rated)
    if failed:
        fig.suptitle(f'{failed} of {len(rows)} logs have no figures (see the table\'s error)',
                     fontsize=9)
    fig.savefig(path, dpi=110)
    return len(pairs)


def _finite(value) -> bool:
    return value is not None and math.isfinite(value)
