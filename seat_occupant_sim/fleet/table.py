"""The fleet table: one row per log, flat columns whose set never depends on the results.

The columns are declared here once (name, Arrow type, meaning); the Parquet file, the CSV, the
JSON and docs/fleet.md all come from this list, and a failed log's row has every column, its
figures null.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from seat_occupant_sim import contract
from seat_occupant_sim.comfort import health      # standard library only, like contract
from seat_occupant_sim.model.topology import BODY_NAMES

# Where and through which weighting the replay rates comfort: (location, weighting as the
# summary names it, column tag). From the contract (no model code is imported to read a table);
# the tests check a replay's summary has exactly these.
_TOTAL = '+'.join((contract.HORIZONTAL_WEIGHTING, contract.HORIZONTAL_WEIGHTING,
                   contract.DEFAULT_WEIGHTING)                # x, y, z, rx, ry, rz:
                  + (contract.ROTATION_WEIGHTING,) * 3)      # comfort.substep_comfort
COMFORT_SLOTS = (tuple((loc, contract.DEFAULT_WEIGHTING, contract.DEFAULT_WEIGHTING)
                       for loc in contract.VERTICAL_LOCATIONS + (contract.FLOOR_LOCATION,))
                 + tuple((loc, contract.HORIZONTAL_WEIGHTING, contract.HORIZONTAL_WEIGHTING)
                         for loc in contract.HORIZONTAL_LOCATIONS)
                 + tuple((loc, contract.ROTATION_WEIGHTING, contract.ROTATION_WEIGHTING)
                         for loc in contract.ROTATION_LOCATIONS)
                 + ((contract.TOTAL_LOCATION, _TOTAL, None),))
_WHERE = {'seat': 'seat, vertical (with input.mounting floor: the seat surface)',
          contract.FLOOR_LOCATION: 'floor under the seat, vertical: the input with '
                                   'input.mounting floor (null with mounting seat)',
          'seat_x': 'seat, fore-aft (levelled)',
          'seat_y': 'seat, lateral (levelled)',
          'seat_rx': 'seat, roll (angular: rad/s^2, VDV rad/s^1.75; no Annex C class)',
          'seat_ry': 'seat, pitch (angular: rad/s^2, VDV rad/s^1.75; no Annex C class)',
          'seat_rz': 'seat, yaw (angular: rad/s^2, VDV rad/s^1.75; no Annex C class)',
          contract.TOTAL_LOCATION: 'seat, point vibration total value of its six axes, seat_x, '
                                   'seat_y, seat, seat_rx, seat_ry, seat_rz (ISO 2631-1 8.2.3, k '
                                   'of the rotations in m/rad; MTVV and crest factor undefined: '
                                   'null)'}
# Health (comfort/health.py), the log as one partial exposure of a day over its own rated time;
# the day's sums are `fleet --group-by` (fleet/daily.py). Axes as the replay's health block.
HEALTH_AXES = health.AXES
_K = {axis: health.FACTORS[axis].k for axis in HEALTH_AXES}
HEALTH_FACTORS = ('health factors of the seat, ISO 2631-1 7.2.3: k = 1.4 x, 1.4 y, 1 z, not '
                  'comfort\'s k = 1')
COMFORT_FIGURES = (('a_w', 'frequency-weighted RMS acceleration a_w, m/s^2'),
                   ('vdv', 'vibration dose value, m/s^1.75'),
                   ('mtvv', 'maximum transient vibration value (1 s running RMS), m/s^2'),
                   ('crest_factor', 'crest factor max|a_w(t)| / a_w'),
                   ('class', 'ISO 2631-1 Annex C comfort reaction(s) to a_w'))


@dataclass(frozen=True)
class Column:
    name: str
    type: pa.DataType
    doc: str


# The seat under the pelvis (input.mounting floor; the replay summary's seat block): (name
# after seat_, type, meaning).
SEAT_COLUMNS = (
    ('preset', pa.string(), 'the seat under the pelvis with input.mounting floor (null with '
                            'mounting seat, or seat.preset rigid: no seat)'),
    ('SEAT_percent', pa.float64(), 'SEAT value (ISO 10326-1) of that seat: a_w of the seat '
                                   'surface / a_w of the floor x 100 %, Wk (null without a seat)'),
    ('end_stop_contacts', pa.int64(), 'times its suspension ran onto an end stop (null without '
                                      'a suspension)'),
    ('max_travel_m', pa.float64(), 'largest excursion of its suspension from rest, m (null '
                                   'without a suspension)'),
)
# A row without figures says why in its status (and error).
STATUSES = {
    'ok': 'rated: the figures are in the row',
    'unreadable': 'no log there, or one that cannot be read (error says why)',
    'no_seat_topic': 'no seat-motion topic (or not the one --topic names)',
    'no_samples': 'the seat topic holds no sample the model could use',
    'no_vertical': 'no vertical found in the seat motion (set the axis)',
    'failed': 'the replay broke on the log (error says how)',
    'not_rated': 'the task never returned (worker lost)',
}


def _columns() -> tuple[Column, ...]:
    columns = [
        Column('path', pa.string(), 'the log: a file or a bag folder, absolute'),
        Column('size_bytes', pa.int64(), 'its size when rated (a bag folder: all its files)'),
        Column('mtime_ns', pa.int64(), 'its modification time when rated (newest file), ns'),
        Column('settings', pa.string(), 'hash of the settings: model, integration, topic, '
               'axis, gravity, CSV columns'),
        Column('status', pa.string(), '; '.join(f"'{name}': {meaning}" for name, meaning
                                                 in STATUSES.items())),
        Column('error', pa.string(), 'why the log has no figures; null when status is ok'),
        Column('topic', pa.string(), 'seat-motion topic replayed'),
        Column('type', pa.string(), 'its message type'),
        Column('duration_s', pa.float64(), 'log time from first to last seat sample, s'),
        Column('samples', pa.int64(), 'seat samples the model answered'),
        Column('input_rate_hz', pa.float64(), 'seat sample rate: the nominal rate comfort '
               'was rated at, else (samples - 1) / duration, Hz'),
        Column('wall_s', pa.float64(), 'wall-clock time of the replay on its worker, s'),
        Column('seat_peak_m_s2', pa.float64(), 'peak |seat acceleration| (gravity removed), '
               'm/s^2'),
        Column('seat_rms_m_s2', pa.float64(), 'RMS seat acceleration, m/s^2'),
    ]
    columns += [Column(f'seat_{name}', kind, doc) for name, kind, doc in SEAT_COLUMNS]
    for body in BODY_NAMES:
        columns += [Column(f'{body}_peak_ar', pa.float64(), f'peak |{body} acceleration| / '
                           'peak |seat acceleration|, whole log'),
                    Column(f'{body}_rms_ar', pa.float64(), f'RMS {body} acceleration / RMS '
                           'seat acceleration, whole log')]
    for location, weighting, tag in COMFORT_SLOTS:
        for figure, doc in COMFORT_FIGURES:
            columns.append(Column(comfort_column(location, tag, figure),
                                  pa.string() if figure == 'class' else pa.float64(),
                                  f'{_WHERE.get(location, location)}, {weighting}: {doc}'))
    columns += [
        Column('log_start_ns', pa.int64(), 'log (receive) time of the first seat sample, ns '
               'since the epoch (fleet --group-by date takes its UTC date)'),
        Column('health_exposure_s', pa.float64(), 'the rated time the health figures are '
               'over (the log as one partial exposure), s'),
        Column('health_dominant_axis', pa.string(), f'seat axis of the highest k·a_w '
               f'({HEALTH_FACTORS})'),
        Column('health_a8_m_s2', pa.float64(), 'partial daily exposure A_i(8) = k·a_w·'
               '√(T / 8 h) of the dominant axis over health_exposure_s, m/s^2 '
               f'({HEALTH_FACTORS})'),
    ]
    columns += [Column(f'health_a8_{axis}_m_s2', pa.float64(), f'partial A_i(8) of seat axis '
                       f'{axis}, k = {_K[axis]:g} in it (null: axis not in the log), m/s^2')
                for axis in HEALTH_AXES]
    columns.append(Column('health_vdv_m_s1_75', pa.float64(), 'highest k·VDV of the seat axes '
                          f'over health_exposure_s, m/s^1.75 ({HEALTH_FACTORS})'))
    columns += [Column(f'health_vdv_{axis}_m_s1_75', pa.float64(), f'k·VDV of seat axis '
                       f'{axis}, k = {_K[axis]:g} in it, m/s^1.75') for axis in HEALTH_AXES]
    columns += [
        Column('health_exceeds_action', pa.bool_(), 'the log alone: A(8) above the action '
               'value 0.5 m/s^2 of Directive 2002/44/EC (the day: fleet --group-by)'),
        Column('health_exceeds_limit', pa.bool_(), 'the log alone: A(8) above the limit '
               'value 1.15 m/s^2'),
        Column('health_zone', pa.string(), "ISO 2631-1 Annex B caution zone by eq. B.1 of the "
               "log alone over its time: 'below', 'within', 'above'; null under 10 min"),
    ]
    columns += [Column('problem_count', pa.int64(), 'problems the replay reported'),
                Column('problems', pa.string(), 'those problems, one per line')]
    return tuple(columns)


def health_columns(block: dict | None) -> dict:
    """The health columns of a replay summary's health block (comfort.health); {} without."""
    if not block:
        return {}
    out = {'health_exposure_s': block['exposure_s'],
           'health_dominant_axis': block['dominant_axis'], 'health_a8_m_s2': block['a8_m_s2'],
           'health_vdv_m_s1_75': block['vdv_exposure_m_s1_75'],
           'health_exceeds_action': block['exceeds_action'],
           'health_exceeds_limit': block['exceeds_limit'], 'health_zone': block['zone']}
    for axis, entry in block['axes'].items():
        out[f'health_a8_{axis}_m_s2'] = entry['a8_m_s2']
        out[f'health_vdv_{axis}_m_s1_75'] = entry['vdv_exposure_m_s1_75']
    return out


def comfort_column(location: str, tag: str | None, figure: str) -> str:
    """E.g. ``comfort_head_Wk_a_w``; ``comfort_seat_total_a_w`` (no tag)."""
    return f'comfort_{location}_{tag}_{figure}' if tag else f'comfort_{location}_{figure}'


COLUMNS = _columns()
SCHEMA = pa.schema([(c.name, c.type) for c in COLUMNS])
NAMES = tuple(SCHEMA.names)


def read_rows(path: Path) -> tuple[list[dict], str | None]:
    """Rows of an earlier run's table, and a note when it cannot be reused (other columns)."""
    if not path.exists():
        return [], None
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as error:
        return [], f'{path} is not a readable Parquet table ({error}): it will be replaced'
    if tuple(table.schema.names) != NAMES:
        return [], f'{path} has other columns (an older version?): it will be replaced'
    return table.to_pylist(), None


def write_rows(rows: list[dict], out: Path, csv: Path | None = None) -> pa.Table:
    """Write the rows (sorted by path) to Parquet, and CSV if asked; each file replaced whole
    through a temporary file, so an interrupted write leaves the old one."""
    table = pa.Table.from_pylist(sorted(rows, key=lambda r: r['path']), schema=SCHEMA)
    _replace(out, lambda tmp: pq.write_table(table, tmp))
    if csv is not None:
        _replace(csv, lambda tmp: pa_csv.write_csv(table, tmp))
    return table


def _replace(path: Path, write) -> None:
    tmp = path.with_name(f'.{path.name}.{os.getpid()}.tmp')
    try:
        write(str(tmp))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
