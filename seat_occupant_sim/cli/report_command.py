"""``seat-occupant report``: a logged drive replayed and drawn as an HTML page and a PNG."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from seat_occupant_sim.cli.inputs import (add_csv_options, add_exposure_option, add_model_options,
                                          add_seat_options, exposure_s, InputError, load_model,
                                          log_reading, seat_options)


def register(subparsers) -> None:
    """Add the ``report`` sub-command."""
    parser = subparsers.add_parser(
        'report', help='replay a rosbag2 log and draw it: self-contained HTML page, PNG',
        description='Run the occupant model over the seat motion of LOG (as replay does) and '
                    'write a page that opens offline: accelerations, running peak ARs, ride '
                    'comfort, health exposure, and the seat-to-head transmissibility measured '
                    'from the drive '
                    'beside the model\'s and ISO 5982\'s.')
    parser.add_argument('log', type=Path, metavar='LOG',
                        help='any log replay reads: .mcap, .db3, .bag, a bag directory, a CSV')
    parser.add_argument('--html', type=Path, metavar='OUT.html', help='write the page here')
    parser.add_argument('--png', type=Path, metavar='OUT.png', help='write the figures here')
    parser.add_argument('--overwrite', action='store_true', help='replace existing outputs')
    parser.add_argument('--topic', help='seat-motion topic (as for replay)')
    add_seat_options(parser)
    add_csv_options(parser)
    add_model_options(parser, config_help='node YAML or model YAML')
    add_exposure_option(parser)
    parser.set_defaults(func=run)


class _Usage(Exception):
    """Nothing asked for, or options that do not go together."""


def run(args: argparse.Namespace) -> int:
    """Handler: 0 when the outputs were written, 2 for a bad request or a log without seat
    motion, 1 for a file problem."""
    from seat_occupant_sim.bag.seat_log import SeatMotionError

    try:
        outputs = [p for p in (args.html, args.png) if p is not None]
        if not outputs:
            raise _Usage('give --html OUT.html and/or --png OUT.png')
        for path in outputs:
            if path.exists() and not args.overwrite:
                raise FileExistsError(f'{path} exists (use --overwrite)')
        exposure = exposure_s(args)
        params, integration = load_model(args)
        from seat_occupant_sim.report.drive import replay_drive
        drive = replay_drive(args.log, params, integration, exposure, seat_options(args),
                             **log_reading(args, args.log))
        title = f'Drive report: {args.log.name}'
        if args.html is not None:
            from seat_occupant_sim.report.html import write_html
            size = write_html(drive, args.html, title)
            print(f'wrote {args.html} ({size / 1e6:.2f} MB)', file=sys.stderr)
        if args.png is not None:
            from seat_occupant_sim.report.png import write_png
            write_png(drive, args.png, title)
            print(f'wrote {args.png}', file=sys.stderr)
    except (_Usage, SeatMotionError, InputError) as err:
        print(f'seat-occupant report: {err}', file=sys.stderr)
        return 2
    except (FileExistsError, ValueError, OSError) as err:
        print(f'seat-occupant report: {err}', file=sys.stderr)
        return 1
    for problem in drive.summary.problems:
        print(f'problem: {problem}', file=sys.stderr)
    return 0
