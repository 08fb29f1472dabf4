"""Inputs several sub-commands take, declared and read in one place: how a log's seat samples
are read (bags, or a CSV read as a log), the candidate columns of a CSV, and the model.

The helpers add their options where the command lists them, with the wording of its --help
(the meaning, types, choices and defaults are the same everywhere); the handlers read them
back through log_reading, read_csv_columns and load_model.
"""

import argparse
from pathlib import Path

import numpy as np

from seat_occupant_sim import contract

AXIS_HELP = ('vertical of the seat motion in sensor axes: auto (default: the gravity direction '
             "the readings show, any mounting) or x, y, z with '-' in front if upside down "
             '(write --axis=-z)')
FORWARD_HELP = 'sensor axis that, levelled, is fore-aft (seat_x; default x)'
SEAT_POSITION_HELP = ('the seat pan centre in the sensor\'s frame, m (default 0,0,0: the sensor '
                      'is at the seat); the seat then moves with the rigid body, from the '
                      'input\'s angular motion')
GRAVITY_HELP = 'the log is gravity-free already (default: subtract 9.80665 from the vertical)'
CONFIG_HELP = 'node YAML or model YAML with model: and integration: sections'


class InputError(Exception):
    """A problem with the user's input, reported as one line."""


def add_seat_options(parser: argparse.ArgumentParser, *, axis_help: str = AXIS_HELP,
                     forward_help: str | None = FORWARD_HELP, gravity_help: str = GRAVITY_HELP,
                     time_source: bool = True) -> None:
    """--axis, --forward and --seat-position (unless forward_help is None), --keep-gravity and
    --time-source (if asked): how a log's readings become seat motion; log_reading passes
    them on (--forward and --seat-position go in ReplayOptions: seat_options)."""
    parser.add_argument('--axis', default=contract.DEFAULT_VERTICAL_AXIS,
                        choices=contract.VERTICAL_AXES, help=axis_help)
    if forward_help is not None:
        parser.add_argument('--forward', default=contract.DEFAULT_FORWARD_AXIS,
                            choices=contract.SIGNED_AXES, help=forward_help)
        parser.add_argument('--seat-position', type=seat_position, metavar='X,Y,Z',
                            default=contract.DEFAULT_SEAT_POSITION_M, help=SEAT_POSITION_HELP)
    parser.add_argument('--keep-gravity', action='store_true', help=gravity_help)
    if time_source:
        parser.add_argument('--time-source', choices=('header', 'log'), default='header',
                            help='stamp samples by header stamp (default) or by log time')


def log_reading(args: argparse.Namespace, path: Path | None = None) -> dict:
    """The seat-log keywords of run_replay / replay_drive from --topic, add_seat_options' and
    add_csv_options' options (--forward goes in ReplayOptions); ``path``: the log, to tell
    that a CSV needs its columns named."""
    reading = dict(topic=args.topic, axis=args.axis, remove_gravity=not args.keep_gravity)
    if hasattr(args, 'time_source'):
        reading['time_source'] = args.time_source
    csv = csv_format(args, path)
    if csv is not None:
        if args.topic is not None:
            raise InputError('--topic is for a log, not a CSV')
        reading['csv'] = csv
        if len(csv.columns) == 1:
            reading['axis'] = _one_column_axis(args.axis)
    return reading


def seat_position(text: str) -> tuple[float, float, float]:
    """--seat-position X,Y,Z as three metres, refused with the reason (argparse's type)."""
    from seat_occupant_sim.seat_motion.seat_position import seat_position_problem
    try:
        values = tuple(float(v) for v in text.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError(f'X,Y,Z in metres expected, got {text!r}') from None
    problem = seat_position_problem(values)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return values


def seat_options(args: argparse.Namespace) -> dict:
    """The ReplayOptions keywords of add_seat_options: --forward, --seat-position."""
    return dict(forward=args.forward, seat_position_m=args.seat_position)


def add_csv_options(parser: argparse.ArgumentParser, *, candidates: bool = False,
                    file_option: bool = False) -> None:
    """How a CSV's columns become seat readings (csv_format). ``candidates`` (predict): --csv
    FILE and --rate HZ required, each --column named a candidate (gravity-free); else the CSV
    is a log (``file_option``: given as --csv FILE instead of a log) with --column (the
    vertical) or --columns X,Y,Z (sensor axes) and its time."""
    if candidates or file_option:
        parser.add_argument('--csv', type=Path, metavar='FILE', required=candidates,
                            help='CSV (or space- or tab-separated) time series' + (
                                '' if candidates else ', instead of a log'))
    if candidates:
        parser.add_argument('--column', metavar='NAME[,NAME...]', required=True,
                            help='CSV column(s) of gravity-free seat acceleration, one '
                                 'candidate each (by header name, or 1-based number)')
        parser.add_argument('--rate', type=float, metavar='HZ', required=True,
                            help='sample rate of the columns, Hz')
    else:
        columns = parser.add_mutually_exclusive_group()
        columns.add_argument('--column', metavar='NAME',
                             help="CSV: the column of the sensor's vertical reading (+g at "
                                  "rest; -g with --axis=-z), by header name or 1-based number")
        columns.add_argument('--columns', metavar='X,Y,Z',
                             help='CSV: the columns of the sensor x, y, z readings (vertical '
                                  'by --axis, as for an Imu)')
        timing = parser.add_mutually_exclusive_group()
        timing.add_argument('--rate', type=float, metavar='HZ', help='CSV: sample rate, Hz')
        timing.add_argument('--time-column', metavar='NAME', help='CSV: column of sample times')
        timing.add_argument('--interval-column', metavar='NAME',
                            help='CSV: column of the time since the previous sample')
        parser.add_argument('--time-unit', choices=tuple(TIME_UNITS), default='s',
                            help='CSV: unit of --time-column / --interval-column (default s)')
    parser.add_argument('--no-header', action='store_true',
                        help='CSV: the first row is data; name columns by number (1-based)')
    parser.add_argument('--scale', type=float, default=1.0, metavar='K',
                        help='CSV: multiply the readings by K to get m/s² (9.80665 for g)')


TIME_UNITS = ('s', 'ms', 'us', 'ns')


def csv_format(args: argparse.Namespace, path: Path | None = None):
    """The CsvFormat of --column/--columns and the time options, or None when no column is
    named (then no CSV-only option may be given, and ``path`` must not be a CSV)."""
    from seat_occupant_sim.bag.csv_log import CsvFormat
    from seat_occupant_sim.fleet.logs import is_csv, looks_like_a_log
    columns = (args.column,) if args.column else tuple(
        name.strip() for name in (args.columns or '').split(',')) if args.columns else ()
    given = [option for option, value in (
        ('--rate', args.rate), ('--time-column', args.time_column),
        ('--interval-column', args.interval_column), ('--no-header', args.no_header or None),
        ('--scale', None if args.scale == 1.0 else args.scale),
        ('--time-unit', None if args.time_unit == 's' else args.time_unit)) if value is not None]
    if not columns:
        if given:
            raise InputError(f'{", ".join(given)}: for a CSV, which needs --column NAME or '
                             '--columns X,Y,Z')
        if path is not None and is_csv(path):
            raise InputError(f'{path} is a CSV: name its seat column(s) with --column NAME or '
                             '--columns X,Y,Z, and its time (--rate, --time-column or '
                             '--interval-column)')
        return None
    if path is not None and (path.is_dir() or looks_like_a_log(path)):
        raise InputError(f'--column and --columns are for a CSV; {path} is a bag')
    if len(columns) == 1:
        up = -1.0 if _one_column_axis(args.axis).startswith('-') else 1.0
        rest = 0.0 if args.keep_gravity else up * contract.GRAVITY_M_S2
    else:
        rest = None
    try:
        return CsvFormat(columns, rate_hz=args.rate, time_column=args.time_column,
                         interval_column=args.interval_column, time_unit=args.time_unit,
                         header=not args.no_header, scale=args.scale, rest_m_s2=rest)
    except ValueError as err:
        raise InputError(str(err)) from None


def _one_column_axis(axis: str) -> str:
    """One CSV column is the sensor's vertical: it reads +g at rest (z) or -g (-z)."""
    if axis == 'auto':
        return 'z'
    if axis not in ('z', '-z'):
        raise InputError(f'--axis {axis}: one CSV column is the vertical itself; --axis z '
                         '(it reads +g at rest, the default) or --axis=-z (it reads -g)')
    return axis


def read_csv_columns(path: Path, names: list[str], header: bool) -> np.ndarray:
    """Whole numeric columns (k, n) of a CSV, read as a log's (csv_log: delimiter, header,
    columns by name or number); rows that are not all numbers are refused."""
    from seat_occupant_sim.bag.csv_log import CsvFormat, CsvLog
    from seat_occupant_sim.bag.log_files import LogPathError
    try:
        logs = [CsvLog(path, CsvFormat((name,), rate_hz=1.0, header=header)) for name in names]
        columns = [np.concatenate([xyz[:, 2] for _, xyz, _ in log.blocks()] or [np.empty(0)])
                   for log in logs]
    except LogPathError as err:
        raise InputError(str(err)) from None
    problems = [p for log in logs for p in log.problems]
    if problems:
        raise InputError('; '.join(problems))
    for name, values in zip(names, columns):
        if values.size == 0 or not np.all(np.isfinite(values)):
            raise InputError(f'{path} column {name!r} is empty or holds NaN/inf values')
    return np.stack(columns)


def add_exposure_option(parser: argparse.ArgumentParser) -> None:
    """--exposure-hours H: the daily exposure time the health block (comfort.health) is for."""
    parser.add_argument('--exposure-hours', type=float, metavar='H',
                        help='health: the daily exposure time A(8) and the VDV dose are for, '
                             'hours (default: the rated length of the record)')


def exposure_s(args: argparse.Namespace) -> float | None:
    """--exposure-hours in seconds (None when not given); InputError unless positive."""
    hours = args.exposure_hours
    if hours is None:
        return None
    if not 0 < hours < float('inf'):
        raise InputError(f'--exposure-hours must be a positive number of hours, got {hours:g}')
    return hours * 3600.0


def add_model_options(parser: argparse.ArgumentParser, *,
                      config_help: str = CONFIG_HELP) -> None:
    """--config FILE or --preset NAME, one or the other (load_model)."""
    model = parser.add_mutually_exclusive_group()
    model.add_argument('--config', type=Path, help=config_help)
    model.add_argument('--preset', help='model preset name (config/presets)')
    _add_mounting_options(parser)


def _add_mounting_options(parser: argparse.ArgumentParser) -> None:
    """--mounting and --seat: input.mounting and seat.preset, over --config's."""
    parser.add_argument('--mounting', choices=('seat', 'floor'),
                        help='where the sensor is: seat (the seat surface; default) or floor '
                             '(the seat\'s base: --seat carries the occupant)')
    parser.add_argument('--seat', metavar='NAME',
                        help='with --mounting floor: the seat under the pelvis, rigid (default) '
                             'or a seat of config/seats (car_cushion, suspension_seat) or a '
                             'seat .yaml file')


def add_occupant_model_options(parser: argparse.ArgumentParser) -> None:
    """comfort's and predict's --config FILE and --preset NAME: worded for the occupant; as
    they always were, argparse takes both and load_model refuses the pair."""
    parser.add_argument('--config', type=Path, metavar='FILE',
                        help='model YAML (ROS params file or plain) for the occupant')
    parser.add_argument('--preset', metavar='NAME', help='model preset for the occupant')
    _add_mounting_options(parser)


def load_model(args: argparse.Namespace) -> tuple:
    """(ModelParams, IntegrationParams) of --config or --preset, else the defaults, with
    --mounting and --seat over them.

    Raises ParameterError (a ValueError) for a refused value or both options given, OSError
    for a config file that cannot be read.
    """
    from seat_occupant_sim.model import ParameterError, load_config_file, model_from_options
    from seat_occupant_sim.model.options import read_config_options
    if args.config is not None and args.preset is not None:
        raise ParameterError('give --config or --preset, not both')
    mounting = {name: value for name, value in (('input.mounting', args.mounting),
                                                 ('seat.preset', args.seat))
                if value is not None}
    if args.config is not None:
        if not mounting:
            return load_config_file(args.config)
        return model_from_options({**read_config_options(args.config), **mounting})
    return model_from_options(mounting if args.preset is None
                              else {'model.preset': args.preset, **mounting})
