"""A comfort report: signals per location in, figures per location and weighting out.

Shared by the ``seat-occupant comfort`` command and the replay summary; the text and JSON
forms are built here so that both print the same thing.
"""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
import json
import math

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.digital import filter_error
from seat_occupant_sim.comfort.health import HealthAssessment, assess_figures
from seat_occupant_sim.comfort.metrics import ComfortFigures, evaluate
from seat_occupant_sim.comfort.seat_value import seat_value_percent
from seat_occupant_sim.comfort.weightings import WEIGHTINGS

#: Above this deviation of the digital |W| from the analogue one the report says so.
ACCURACY_WARNING = 0.02

_JSON_KEYS = ('a_w', 'running_rms', 'mtvv', 'vdv', 'crest_factor', 'mtvv_ratio', 'vdv_ratio',
              'msdv', 'peak', 'running_rms_exp', 'mtvv_exp', 'duration_s', 'sample_count')


@dataclass(frozen=True)
class FilterAccuracy:
    """How far the digital weighting at one sample rate is from the analogue definition."""

    weighting: str
    sample_rate_hz: float
    max_error: float
    band_hz: tuple[float, float]

    def describe(self) -> str:
        """One human line."""
        low, high = self.band_hz
        return (f'{self.weighting} at {self.sample_rate_hz:g} Hz: digital |W| within '
                f'{100.0 * self.max_error:.2f} % of the analogue definition over '
                f'{low:g}-{high:g} Hz')


@dataclass(frozen=True)
class LocationFigures:
    """The figures of one measuring location, by weighting name."""

    sample_rate_hz: float
    figures: dict[str, ComfortFigures]


@dataclass(frozen=True)
class ComfortReport:
    """Figures per location ('seat', 'head', ...) and weighting, with notes for the reader."""

    source: str
    locations: dict[str, LocationFigures]
    notes: tuple[str, ...] = ()
    accuracy: tuple[FilterAccuracy, ...] = ()
    health: HealthAssessment | None = None      # the seat's, clause 7 (k = 1.4, 1.4, 1)
    health_note: str | None = None              # why there is none

    def seat_value(self) -> tuple[str, float] | None:
        """(weighting, SEAT %) with a floor location (a seat under the pelvis), through the
        default vertical weighting when it was rated, else the seat's first; else None."""
        if contract.FLOOR_LOCATION not in self.locations:
            return None
        seat = self.locations[contract.VERTICAL_LOCATIONS[0]].figures
        floor = self.locations[contract.FLOOR_LOCATION].figures
        weighting = (contract.DEFAULT_WEIGHTING if contract.DEFAULT_WEIGHTING in seat
                     else next(iter(seat)))
        return weighting, seat_value_percent({contract.VERTICAL_LOCATIONS[0]: seat[weighting],
                                              contract.FLOOR_LOCATION: floor[weighting]})

    def to_dict(self) -> dict:
        """JSON-ready form: locations → weighting → figures; NaN becomes null; with a floor
        location the SEAT value (contract.SEAT_KEY) and its weighting."""
        seat_value = self.seat_value()
        seat_keys = {} if seat_value is None else {
            contract.SEAT_KEY: _json_number(seat_value[1]), 'SEAT_weighting': seat_value[0]}
        return {
            'standard': 'ISO 2631-1:1997',
            'source': self.source,
            'notes': list(self.notes),
            'sample_rates_hz': {name: loc.sample_rate_hz for name, loc in self.locations.items()},
            'locations': {name: {w: _figures_dict(fig) for w, fig in loc.figures.items()}
                          for name, loc in self.locations.items()},
            'filters': [{'weighting': a.weighting, 'sample_rate_hz': a.sample_rate_hz,
                         'max_error': a.max_error, 'band_hz': list(a.band_hz)}
                        for a in self.accuracy],
            'health': self.health.to_dict() if self.health else None,
            'health_note': self.health_note,
            **seat_keys,
        }

    def to_json(self) -> str:
        """The dictionary form as strict JSON text."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    def format_text(self) -> str:
        """A fixed-width table, one row per location and weighting, then the notes."""
        header = (f'{"location":<10}{"weighting":<10}{"a_w":>8}{"running":>9}{"MTVV":>8}'
                  f'{"VDV":>9}{"crest":>7}{"MTVV/a_w":>9}{"VDV/a_wT¼":>10}  comfort')
        lines = [f'Ride comfort after ISO 2631-1:1997: {self.source}',
                 '(accelerations in m/s², VDV in m/s^1.75, running RMS over the last 1 s; '
                 '* marks a ratio above its limit' + ('; seat_total with the comfort factors '
                                                      'k = 1 (8.2)' if 'seat_total' in
                                                      self.locations else '') + ')', header]
        for name, loc in self.locations.items():
            for weighting, fig in loc.figures.items():
                lines.append(
                    f'{name:<10}{weighting:<10}{_num(fig.a_w):>8}{_num(fig.running_rms):>9}'
                    f'{_num(fig.mtvv):>8}{_num(fig.vdv):>9}{_num(fig.crest_factor, 1):>7}'
                    f'{_num(fig.mtvv_ratio, 2, fig.mtvv_needed):>9}'
                    f'{_num(fig.vdv_ratio, 2, fig.vdv_needed):>10}  '
                    f'{fig.comfort_text or "-"}')
        durations = {f'{fig.duration_s:.1f} s' for loc in self.locations.values()
                     for fig in loc.figures.values()}
        lines.append(f'duration: {", ".join(sorted(durations))}')
        seat_value = self.seat_value()
        if seat_value is not None:
            lines.append(f'SEAT (ISO 10326-1, {seat_value[0]}): {_num(seat_value[1], 1)}% '
                         '(a_w of the seat surface over the floor\'s)')
        if self.health is not None:
            lines.append(self.health.format_text())
        lines.extend(f'filter: {a.describe()}' for a in self.accuracy)
        lines.extend(f'note: {note}' for note in self.notes)
        return '\n'.join(lines)


def _num(value: float, decimals: int = 3, flag: bool = False) -> str:
    text = '-' if math.isnan(value) else f'{value:.{decimals}f}'
    return text + ('*' if flag else ' ')


def _json_number(value: float) -> float | None:
    return None if isinstance(value, float) and math.isnan(value) else value


def _figures_dict(fig: ComfortFigures) -> dict:
    out = {key: _json_number(getattr(fig, key)) for key in _JSON_KEYS}
    out.update(comfort=list(fig.comfort), mtvv_needed=fig.mtvv_needed,
               vdv_needed=fig.vdv_needed, crest_factor_high=fig.crest_factor_high)
    return out


def filter_accuracy(weightings: Iterable[str], rates: Iterable[float]) -> tuple[FilterAccuracy,
                                                                                 ...]:
    """Accuracy of each weighting at each distinct sample rate."""
    out = []
    for rate in sorted(set(rates)):
        for weighting in weightings:
            error, band = filter_error(weighting, rate)
            out.append(FilterAccuracy(weighting, rate, error, band))
    return tuple(out)


def accuracy_notes(accuracy: Iterable[FilterAccuracy]) -> tuple[str, ...]:
    """Warnings for the filters whose deviation exceeds ACCURACY_WARNING."""
    return tuple(f'low sample rate for {a.weighting} at {a.sample_rate_hz:g} Hz: the digital '
                 f'weighting is off the analogue one by up to {100 * a.max_error:.1f} % '
                 f'(over {100 * ACCURACY_WARNING:g} %) in {a.band_hz[0]:g}-{a.band_hz[1]:g} Hz, '
                 'most near the top of the band'
                 for a in accuracy if a.max_error > ACCURACY_WARNING)


def build_report(locations: Mapping[str, LocationFigures], source: str = '',
                 notes: Iterable[str] = (), exposure_s: float | None = None) -> ComfortReport:
    """A report from figures already computed (e.g. by streaming meters), with accuracy notes
    and the seat's health assessment over ``exposure_s`` (default: the rated length).

    ValueError when a figure overflowed to infinity: finite input too large for the sums
    (a_w needs the squares, VDV the fourth powers), never printed as inf.
    """
    for name, loc in locations.items():
        for weighting, fig in loc.figures.items():
            for key in _JSON_KEYS:
                if math.isinf(getattr(fig, key)):
                    raise ValueError(f'{name} {weighting}: {key} overflows to infinity (input '
                                     'too large for its sums of powers); refused')
    weightings = tuple(dict.fromkeys(w for loc in locations.values() for w in loc.figures
                                     if w in WEIGHTINGS))    # not a total's 'Wd+Wd+Wk'
    accuracy = filter_accuracy(weightings, (loc.sample_rate_hz for loc in locations.values()))
    health, why_not = assess_figures({name: loc.figures for name, loc in locations.items()},
                                     exposure_s)
    return ComfortReport(source, dict(locations), tuple(notes) + accuracy_notes(accuracy),
                         accuracy, health, why_not)


def comfort_report(signals: Mapping[str, tuple[np.ndarray, float]],
                   weightings: Iterable[str] = ('Wk',), source: str = '',
                   settle_s: float = 0.0, notes: Iterable[str] = (),
                   exposure_s: float | None = None) -> ComfortReport:
    """Evaluate each (samples, sample rate) signal through each weighting.

    ``signals`` maps a location name to its unweighted acceleration (m/s²) and rate (Hz);
    ``settle_s`` is passed to ``evaluate`` (start transient left out of the figures).
    """
    weightings = tuple(weightings)
    locations = {
        name: LocationFigures(float(fs), {w: evaluate(samples, fs, w, settle_s=settle_s)
                                          for w in weightings})
        for name, (samples, fs) in signals.items()}
    return build_report(locations, source, notes, exposure_s)
