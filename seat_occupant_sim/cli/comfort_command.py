"""``seat-occupant comfort``: ISO 2631-1 ride comfort of a seat record and the predicted occupant.

Input is a log (the seat topic; a rosbag2 bag directory or storage file, compressed or not, a
ROS 1 bag) or a CSV time series read as a log (--csv FILE with --column or --columns); the
report covers the seat and, unless ``--seat-only``, the head and torso the occupant model
predicts for it. Vertical weightings are rated through the offline engine, as replay rates
them (any input rate); --seat-only with another weighting or --settle runs the ISO filters
at the input's own rate.
The ISO filters (scipy.signal) and the occupant run are imported inside the handler, so the
other sub-commands do not pay for them.
"""

import argparse
from pathlib import Path
import sys

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.cli.inputs import (add_csv_options, add_exposure_option,
                                          add_occupant_model_options, add_seat_options,
                                          exposure_s, InputError, load_model, log_reading,
                                          seat_options)
from seat_occupant_sim.comfort.weightings import WEIGHTINGS

PROG = 'seat-occupant comfort'


def register(subparsers) -> None:
    """Add the ``comfort`` sub-command."""
    parser = subparsers.add_parser(
        'comfort', help='ISO 2631-1 ride comfort of a seat record and the predicted occupant',
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('log', nargs='?', type=Path, help='rosbag2 log with the seat topic: bag '
                        'directory, .mcap or .db3 file')
    parser.add_argument('--topic', help='seat topic in the log (default: the one seat topic)')
    add_seat_options(parser, axis_help='vertical of the log\'s seat motion: auto (default: the '
                     'gravity direction found) or a signed sensor axis (write --axis=-z)',
                     forward_help='sensor axis that, levelled, is fore-aft (default x)',
                     gravity_help='the log is gravity-free already', time_source=False)
    add_csv_options(parser, file_option=True)
    parser.add_argument('--weighting', default='Wk', metavar='W[,W...]',
                        help=f'weighting(s), comma separated, of {", ".join(WEIGHTINGS)} '
                             '(default Wk)')
    parser.add_argument('--settle', type=float, default=0.0, metavar='S',
                        help='leave the first S seconds out of the figures (filter start-up)')
    parser.add_argument('--seat-only', action='store_true',
                        help='report the seat only, without running the occupant model')
    add_occupant_model_options(parser)
    add_exposure_option(parser)
    parser.add_argument('--json', action='store_true', help='print the report as JSON')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler: 0 on success, 2 with a one-line error on bad input."""
    from seat_occupant_sim.bag.seat_log import SeatMotionError
    try:
        weightings = _weightings(args.weighting)
        path = _input(args)
        reading = log_reading(args, path)
        if args.csv is not None and 'csv' not in reading:
            raise InputError('--csv needs --column NAME or --columns X,Y,Z, and --rate HZ, '
                             '--time-column NAME or --interval-column NAME')
        engine = not args.seat_only or (
            not args.settle and all(w in contract.VERTICAL_WEIGHTINGS for w in weightings))
        if not engine and load_model(args)[0].seat is not None:
            raise InputError('--mounting floor with a seat: the seat surface is the model\'s '
                             '(its pelvis), rated from the engine only: give a vertical '
                             'weighting and no --settle, or no --seat')
        report = (_engine_report(args, path, reading, weightings) if engine
                  else _filtered_report(args, path, reading, weightings))
    except (InputError, SeatMotionError, ValueError, OSError) as error:
        print(f'{PROG}: error: {error}', file=sys.stderr)
        return 2
    print(report.to_json() if args.json else report.format_text())
    return 0


def _input(args: argparse.Namespace) -> Path:
    if (args.log is None) == (args.csv is None):
        raise InputError('give either a log or --csv FILE')
    return args.log if args.log is not None else args.csv


def _engine_report(args: argparse.Namespace, path: Path, reading: dict,
                   weightings: tuple[str, ...]):
    """The log (or CSV) through the offline engine, as replay rates it (from the model's
    substeps, so any input rate works), once per vertical weighting; the reports merged;
    --seat-only keeps the seat's locations."""
    from seat_occupant_sim.comfort.report import build_report
    from seat_occupant_sim.offline import ReplayOptions, run_replay
    _vertical_only(weightings)
    if args.settle:
        raise InputError('--settle applies to --seat-only (the model starts at rest)')
    locations, notes = {}, []
    for weighting in weightings:
        summary = run_replay(path, *load_model(args), **reading,
                             options=ReplayOptions(weighting=weighting, **seat_options(args)))
        if summary.comfort is None:
            raise InputError('; '.join(summary.problems) or f'{path}: nothing to rate')
        for name, loc in summary.comfort.locations.items():
            if args.seat_only and not (name.startswith(contract.VERTICAL_LOCATIONS[0])
                                       or name == contract.FLOOR_LOCATION):
                continue
            if name in locations:
                locations[name].figures.update(loc.figures)
            else:
                locations[name] = loc
        notes = [f'seat input: {summary.seat_input["vertical"]}',
                 f'seat position: {summary.seat_input["seat_position"]}',
                 *summary.comfort.notes[:3], *summary.problems]
        if not args.seat_only:
            notes += [f'UNSTABLE STEP, head and torso figures meaningless: {reason}'
                      for reason in summary.unstable_step]
    return build_report(locations, f'{path} topic {summary.topic}', notes, exposure_s(args))


def _filtered_report(args: argparse.Namespace, path: Path, reading: dict,
                     weightings: tuple[str, ...]):
    """--seat-only with a weighting the engine does not rate or --settle: the ISO filters
    run at the input's own rate, which must suit each weighting."""
    from seat_occupant_sim.comfort.digital import minimum_sample_rate
    from seat_occupant_sim.comfort.report import comfort_report
    from seat_occupant_sim.comfort.series import to_uniform
    chunks, source, notes = _load_seat(args, path, reading)
    csv = reading.get('csv')
    seat = to_uniform(*(np.concatenate(parts) for parts in zip(*chunks)),
                      csv.rate_hz if csv is not None else None)
    for weighting in weightings:
        if seat.fs < minimum_sample_rate(weighting):
            raise InputError(f'sample rate {seat.fs:g} Hz is too low for {weighting} at the '
                             f'input\'s rate: it needs at least '
                             f'{minimum_sample_rate(weighting):g} Hz (without --settle, a '
                             'vertical weighting is rated from the model at any rate)')
    return comfort_report({'seat': (seat.samples, seat.fs)}, weightings,
                          f'{source} at {seat.fs:.6g} Hz', args.settle, notes + seat.notes,
                          exposure_s(args))


def _vertical_only(weightings: tuple[str, ...]) -> None:
    for weighting in weightings:
        if weighting not in contract.VERTICAL_WEIGHTINGS:
            raise InputError(f'the occupant is rated with a vertical weighting '
                             f'({", ".join(contract.VERTICAL_WEIGHTINGS)}), not {weighting}; '
                             'use --seat-only for the seat alone with any weighting')


def _weightings(text: str) -> tuple[str, ...]:
    names = tuple(name.strip() for name in text.split(',') if name.strip())
    unknown = [name for name in names if name not in WEIGHTINGS]
    if unknown or not names:
        raise InputError(f'unknown weighting {", ".join(unknown) or repr(text)}; '
                         f'choose from {", ".join(WEIGHTINGS)}')
    return names


Chunks = list[tuple[np.ndarray, np.ndarray]]


def _load_seat(args: argparse.Namespace, path: Path, reading: dict
               ) -> tuple[Chunks, str, tuple[str, ...]]:
    """Stamped vertical seat acceleration chunks (ns, m/s²), source line, notes."""
    if any(args.seat_position):
        raise InputError('--seat-position needs the model run (not --seat-only with this '
                         'weighting or --settle): the angular motion comes from the log')
    from seat_occupant_sim.bag import read_seat_motion   # mcap is loaded for logs only
    from seat_occupant_sim.seat_motion import SampleCleaner, SeatFrame
    frame = SeatFrame(reading['axis'], args.forward, reading['remove_gravity'])
    log = read_seat_motion(path, topic=reading['topic'], csv=reading.get('csv'))
    cleaner = SampleCleaner()
    chunks = []
    for t_ns, xyz in log:
        t_ns, xyz, _ = cleaner.clean(t_ns, xyz)
        seat = frame.transform(t_ns, xyz)
        if seat is None:
            raise InputError(frame.failure)
        chunks.append((t_ns, seat[:, 2]))
    problems = log.problems + cleaner.problems()
    if not any(t_ns.size for t_ns, _ in chunks):
        raise InputError('; '.join(problems + [f'{path}: no valid sample']))
    return (chunks, f'{path} topic {log.topic} ({frame.describe()})',
            tuple(problems + ([frame.notice] if frame.notice else [])))
