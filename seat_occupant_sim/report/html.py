"""The drive report as one self-contained HTML page (plotly.js embedded: opens offline).

Accelerations are drawn as min/max envelopes (report.envelope), so an hour's drive stays a
few megabytes and every peak is visible at any zoom; the plots are zoomable.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from seat_occupant_sim.model import BODY_NAMES
from seat_occupant_sim.model.seats import seat_text
from seat_occupant_sim.report.drive import Drive
from seat_occupant_sim.report.figures import (COHERENCE_TRUSTED, COLOURS, SIGNALS,
                                              comfort_rows, measured_seat_transmissibility,
                                              measured_transmissibility,
                                              beyond_axis_note, reference_curves,
                                              running_ratio_view, transmissibility_range)
from seat_occupant_sim.report.health_table import health_section
from seat_occupant_sim.report.transmissibility import Transmissibility

STYLE = ('body{font-family:sans-serif;margin:1.5em;max-width:1200px}'
         'table{border-collapse:collapse;margin:0.5em 0}'
         'td,th{border:1px solid #bbb;padding:0.25em 0.6em;text-align:right}'
         'td.t,th.t{text-align:left}.problem{color:#a00}')


def write_html(drive: Drive, path: str | Path, title: str) -> int:
    """Write the page; returns its size in bytes."""
    parts = [f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>{html.escape(title)}'
             f'</title><style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>',
             _summary(drive),
             '<h2>Accelerations</h2><p>Min/max envelope per time bin of '
             f'{drive.tap.accel.width * 1e-6:g} ms (zoom in with the mouse; double-click '
             'resets).</p>',
             _html(_acceleration_figure(drive), include_js=True),
             '<h2>Running peak acceleration ratios</h2><p>Peak |a_body| / peak |a_seat| over '
             f'the last {drive.tap.sampler.ratios.window_s:g} s, as occupant/acceleration_ratios'
             ' carries it. The grey span is the start-up, while the window fills: drawn, but '
             'the scale is set by the readings after it.</p>',
             _html(peaks_figure(drive)),
             '<h2>Ride comfort (ISO 2631-1:1997)</h2><p>Comfort factors: seat_total is the '
             'point vibration total value with k = 1 on every axis (8.2); the health factors '
             'are in the next section.</p>', _comfort_table(drive), _seat_paragraph(drive),
             health_section(drive.summary.comfort),
             '<h2>Seat-to-head transmissibility</h2>' if drive.params.seat is None else
             '<h2>Seat-to-head and floor-to-seat transmissibility</h2>']
    measured = measured_transmissibility(drive)
    seat = measured_seat_transmissibility(drive)
    if isinstance(seat, str):
        parts.append(f'<p class="problem">Floor-to-seat not measured from this drive: '
                     f'{html.escape(seat)}.</p>')
        seat = None
    elif seat is not None:
        parts.append(f'<p>With the seat {html.escape(drive.params.seat.name)} under the pelvis '
                     'the seat is its surface: H1 = G<sub>floor,seat</sub> / '
                     'G<sub>floor,floor</sub> (the seat\'s transmissibility with the occupant on '
                     'it, the same segments) beside the model\'s seat linearised.</p>')
    if isinstance(measured, str):
        parts.append(f'<p class="problem">Not measured from this drive: '
                     f'{html.escape(measured)}.</p>')
        measured = None
    else:
        parts.append(f'<p>H1 = G<sub>seat,head</sub> / G<sub>seat,seat</sub> from '
                     f'{measured.segments} Hann segments of {measured.segment_s:g} s; points '
                     f'with coherence below {COHERENCE_TRUSTED:g} are faint and do not set the '
                     'scale (zoom out to see any above it). Beside it the model linearised about '
                     'equilibrium and the ISO 5982:2001 idealised seated curve (defined over '
                     '0.5-20 Hz).</p>')
    parts += [_html(transmissibility_figure(drive, measured, seat)), '</body></html>']
    text = '\n'.join(parts)
    Path(path).write_text(text, encoding='utf-8')
    return len(text.encode())


def _html(figure: go.Figure, include_js: bool = False) -> str:
    return figure.to_html(full_html=False, include_plotlyjs=include_js,
                          config={'displaylogo': False})


def _summary(drive: Drive) -> str:
    s = drive.summary
    rows = ''.join(f'<tr><td class="t">{name}</td><td>{_num(s.peak_ratio[name])}</td>'
                   f'<td>{_num(s.rms_ratio[name])}</td></tr>' for name in BODY_NAMES)
    problems = ''.join(f'<li class="problem">{html.escape(p)}</li>' for p in s.problems)
    return (f'<p>{html.escape(s.log)}: {html.escape(s.topic)} ({html.escape(s.type_name)}), '
            f'{s.samples} samples over {s.log_duration_s:.3f} s; model '
            f'{html.escape(drive.params.name)}. Seat: peak {_num(s.seat_peak)} m/s², rms '
            f'{_num(s.seat_rms)} m/s².</p>'
            '<table><tr><th class="t">body</th><th>peak AR</th><th>rms AR</th></tr>'
            f'{rows}</table><p>Whole drive, absolute acceleration over the seat\'s.</p>'
            + (f'<ul>{problems}</ul>' if problems else ''))


def _seat_paragraph(drive: Drive) -> str:
    """The seat under the pelvis (input.mounting floor) and its SEAT value; nothing without."""
    s = drive.summary
    if s.seat is None:
        return ''
    seat_value = s.comfort.seat_value() if s.comfort is not None else None
    value = ('' if seat_value is None else
             f' SEAT (ISO 10326-1, {seat_value[0]}): {_num(seat_value[1], 1)} % (a_w of the '
             'seat surface over the floor\'s; below 100 % the seat isolates).')
    return f'<p>{html.escape(seat_text(s.seat))}.{value}</p>'


def _acceleration_figure(drive: Drive) -> go.Figure:
    env = drive.tap.accel
    t = _f32(env.times_s())
    figure = make_subplots(rows=len(SIGNALS), cols=1, shared_xaxes=True, vertical_spacing=0.01)
    for i, (name, colour) in enumerate(zip(SIGNALS, COLOURS)):
        line = {'color': colour, 'width': 1}
        figure.add_trace(go.Scatter(x=t, y=_f32(env.high[:, i]), line=line, name=name,
                                    legendgroup=name), row=i + 1, col=1)
        figure.add_trace(go.Scatter(x=t, y=_f32(env.low[:, i]), line=line, fill='tonexty',
                                    name=name, legendgroup=name, showlegend=False),
                         row=i + 1, col=1)
        figure.update_yaxes(title_text=f'{name}<br>m/s²', row=i + 1, col=1)
    figure.update_xaxes(title_text='time since the first sample (s)', row=len(SIGNALS), col=1)
    figure.update_layout(height=110 * len(SIGNALS) + 80, margin={'t': 20})
    return figure


def peaks_figure(drive: Drive) -> go.Figure:
    """Running peak ARs, the start-up span marked and out of the scale."""
    view = running_ratio_view(drive)
    t = _f32(view.times_s)
    figure = go.Figure()
    for i, (name, colour) in enumerate(zip(BODY_NAMES, COLOURS[1:])):
        figure.add_trace(go.Scatter(x=t, y=_f32(view.peaks[:, i]), name=name,
                                    line={'color': colour}))
    figure.add_vrect(x0=0.0, x1=view.startup_end_s, fillcolor='#bbb', opacity=0.3,
                     line_width=0, annotation_text='start-up: window filling',
                     annotation_position='top left')
    figure.add_hline(y=1.0, line={'color': '#999', 'width': 1})
    figure.update_layout(xaxis_title='time since the first sample (s)',
                         yaxis_title='running peak AR', yaxis_range=list(view.y_range),
                         height=420, margin={'t': 20})
    return figure


def transmissibility_figure(drive: Drive, measured: Transmissibility | None,
                            seat: Transmissibility | None = None) -> go.Figure:
    """Measured H1 over its coherence, beside the model's and ISO 5982's curves (and with a
    seat under the pelvis the floor-to-seat H1 and the model's seat); the |H| axis set by the
    coherent points and the curves."""
    curves = reference_curves(drive)
    y_range = transmissibility_range(curves, measured, seat)
    figure = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=(0.7, 0.3),
                           vertical_spacing=0.04)
    for estimate, ratio, colour, symbol, coherence in (
            (measured, 'head / seat', COLOURS[1], 'circle', 'coherence'),
            (seat, 'seat / floor', COLOURS[2], 'square', 'coherence (seat / floor)')):
        if estimate is None:
            continue
        trusted = estimate.coherence >= COHERENCE_TRUSTED
        figure.add_trace(go.Scatter(
            x=estimate.frequency_hz, y=abs(estimate.h1), mode='markers',
            marker={'color': colour, 'size': 5, 'symbol': symbol,
                    'opacity': [1.0 if ok else 0.25 for ok in trusted]},
            name=f'measured H1 ({ratio})' + beyond_axis_note(estimate, y_range[1])),
            row=1, col=1)
        figure.add_trace(go.Scatter(x=estimate.frequency_hz, y=estimate.coherence,
                                    line={'color': colour}, name=coherence), row=2, col=1)
    if curves.model_seat is not None:
        figure.add_trace(go.Scatter(x=curves.frequency_hz, y=curves.model_seat,
                                    line={'color': COLOURS[2], 'width': 2},
                                    name=f'model seat {drive.params.seat.name} / floor, '
                                         'linearised'), row=1, col=1)
    figure.add_trace(go.Scatter(x=curves.frequency_hz, y=curves.model_head,
                                line={'color': COLOURS[4], 'width': 2},
                                name=f'model {drive.params.name}, linearised'), row=1, col=1)
    figure.add_trace(go.Scatter(x=curves.frequency_hz, y=curves.iso5982,
                                line={'color': 'black', 'width': 2, 'dash': 'dash'},
                                name='ISO 5982:2001 seated'), row=1, col=1)
    figure.update_xaxes(type='log', range=[math.log10(0.5), math.log10(20.0)])
    figure.update_xaxes(title_text='frequency (Hz)', row=2, col=1)
    figure.update_yaxes(title_text='|head / seat|' + ('' if curves.model_seat is None else
                                                      ', |seat / floor|'),
                        range=list(y_range), row=1, col=1)
    figure.update_yaxes(title_text='coherence', range=[0, 1.05], row=2, col=1)
    figure.update_layout(height=620, margin={'t': 20})
    return figure


def _comfort_table(drive: Drive) -> str:
    rows = comfort_rows(drive)
    if not rows:
        reason = next((p for p in drive.summary.problems if 'comfort' in p),
                      'no comfort figures for this drive')
        return f'<p class="problem">{html.escape(reason)}</p>'
    head = ('<tr><th class="t">location</th><th class="t">weighting</th><th>a_w m/s²</th>'
            '<th>MTVV m/s²</th><th>VDV m/s<sup>1.75</sup></th><th>crest factor</th>'
            '<th>MTVV / a_w</th><th>VDV / (a_w T<sup>¼</sup>)</th>'
            '<th class="t">Annex C</th><th class="t">ISO 2631-1 says</th></tr>')
    body = ''.join(
        f'<tr><td class="t">{r["location"]}</td><td class="t">{r["weighting"]}</td>'
        f'<td>{_num(r["a_w"])}</td><td>{_num(r["mtvv"])}</td><td>{_num(r["vdv"])}</td>'
        f'<td>{_num(r["crest"], 1)}</td><td>{_num(r["mtvv_ratio"], 2)}</td>'
        f'<td>{_num(r["vdv_ratio"], 2)}</td><td class="t">{html.escape(r["comfort"])}</td>'
        f'<td class="t">{html.escape(r["needed"])}</td></tr>' for r in rows)
    notes = ''.join(f'<li>{html.escape(n)}</li>' for n in drive.summary.comfort.notes)
    return f'<table>{head}{body}</table>' + (f'<ul>{notes}</ul>' if notes else '')


def _f32(values) -> np.ndarray:
    """Plot data as float32: half the page, and 7 digits are more than a plot shows."""
    return np.asarray(values, np.float32)


def _num(value: float, decimals: int = 3) -> str:
    return '-' if value is None or not math.isfinite(value) else f'{value:.{decimals}f}'
