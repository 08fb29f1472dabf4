"""One log, one row: the adapter to the per-log replay, and the flattening of its summary.

``replay_summary`` is the only call into the offline engine: it returns exactly what
``seat-occupant replay LOG --json`` prints, so a fleet row and a single replay never disagree.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from seat_occupant_sim import contract
from seat_occupant_sim.fleet.logs import LogFile
from seat_occupant_sim.fleet.table import (COMFORT_FIGURES, COMFORT_SLOTS, NAMES, comfort_column,
                                           health_columns)
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, ModelParams


@dataclass(frozen=True)
class FleetSettings:
    """What every log is rated with (the replay's own defaults otherwise)."""

    params: ModelParams
    integration: IntegrationParams
    topic: str | None = None
    reading: tuple = ()             # other log_reading keywords (axis, remove_gravity), sorted
    csv: object | None = None       # the CsvFormat CSV files are read with; None: no CSV logs
    seat: tuple = ()                # ReplayOptions of where the seat is, other than defaults

    @property
    def key(self) -> str:
        """Changes when anything that changes a rating changes (a re-run then re-rates)."""
        text = repr((self.params, self.integration, self.topic)
                    + ((self.reading, self.csv) if self.reading or self.csv else ())
                    + ((self.seat,) if self.seat else ()))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def replay_summary(path: str, settings: FleetSettings) -> dict:
    """The replay's summary of one log, as ``replay --json`` prints it."""
    from seat_occupant_sim.fleet.logs import is_csv
    from seat_occupant_sim.offline.replay import ReplayOptions, run_replay
    reading = dict(settings.reading)
    if settings.csv is not None and is_csv(path):
        reading['csv'] = settings.csv
        if len(settings.csv.columns) == 1 and reading.get('axis', 'auto') == 'auto':
            reading['axis'] = 'z'              # one column is the vertical (csv_format)
    return run_replay(path, settings.params, settings.integration, topic=settings.topic,
                      options=ReplayOptions(**dict(settings.seat), seat_motion_thread=False),
                      **reading).to_dict()


def rate_log(log: LogFile, settings: FleetSettings) -> dict:
    """The row of one log; a log without figures gives a row whose status and error say
    why."""
    from seat_occupant_sim.bag.seat_log import SeatMotionError
    try:
        summary = replay_summary(log.path, settings)
    except SeatMotionError as error:
        return empty_row(log, settings, error.kind, f'{type(error).__name__}: {error}')
    except Exception as error:  # any log may be broken in any way: the fleet goes on
        return empty_row(log, settings, 'failed', f'{type(error).__name__}: {error}')
    row = summary_row(log, settings, summary)
    if not summary['seat_input'].get('stable_gravity', True):
        row.update(status='no_vertical', error=summary['seat_input']['vertical'])
    elif summary['comfort'] is None or not summary['samples']:
        row.update(status='no_samples', error='; '.join(summary['problems'])
                   or 'no seat sample could be rated')
    return row


def empty_row(log: LogFile, settings: FleetSettings, status: str, error: str) -> dict:
    """A row without figures: every column present, null."""
    row = dict.fromkeys(NAMES)
    row.update(path=log.path, size_bytes=log.size_bytes, mtime_ns=log.mtime_ns,
               settings=settings.key, status=status, error=error)
    return row


def summary_row(log: LogFile, settings: FleetSettings, summary: dict) -> dict:
    """Flatten a replay summary (``replay --json``) into the table's columns."""
    row = empty_row(log, settings, 'ok', None)
    samples, duration = summary['samples'], summary['log_duration_s']
    comfort = summary['comfort']
    rate = comfort['sample_rates_hz'].get('seat') if comfort else None
    if rate is None and samples > 1 and duration > 0:
        rate = (samples - 1) / duration
    row.update(topic=summary['topic'], type=summary['type'], duration_s=duration,
               samples=samples, input_rate_hz=rate, wall_s=summary['wall_s'],
               seat_peak_m_s2=summary['seat_peak_m_s2'], seat_rms_m_s2=summary['seat_rms_m_s2'],
               problem_count=len(summary['problems']), problems='\n'.join(summary['problems']))
    seat = summary.get('seat')
    if seat is not None:
        row.update(seat_preset=seat['preset'], seat_end_stop_contacts=seat['end_stop_contacts'],
                   seat_max_travel_m=seat['max_travel_m'],
                   seat_SEAT_percent=(comfort or {}).get(contract.SEAT_KEY))
    for body in BODY_NAMES:
        row[f'{body}_peak_ar'] = summary['peak_ratio'][body]
        row[f'{body}_rms_ar'] = summary['rms_ratio'][body]
    locations = comfort['locations'] if comfort else {}
    for location, weighting, tag in COMFORT_SLOTS:
        figures = locations.get(location, {}).get(weighting)
        if figures is None:
            continue
        for figure, _ in COMFORT_FIGURES:
            row[comfort_column(location, tag, figure)] = (
                ' / '.join(figures['comfort']) or None if figure == 'class'
                else figures[figure])
    row.update(health_columns((comfort or {}).get('health')),
               log_start_ns=summary.get('log_start_ns'))
    return row
