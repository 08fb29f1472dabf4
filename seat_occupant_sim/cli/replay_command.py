"""``seat-occupant replay``: a logged drive through the occupant model, offline or live."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from seat_occupant_sim.bag.seat_cdr import SEAT_TYPES
from seat_occupant_sim.cli.inputs import (add_csv_options, add_exposure_option, add_model_options,
                                          add_seat_options, exposure_s, InputError, load_model,
                                          log_reading, seat_options)
from seat_occupant_sim.cli.terminate import sigterm_as_interrupt, Terminated
from seat_occupant_sim.visual.marker_geometry import DEFAULT_RATE_HZ as DEFAULT_MARKERS_HZ

DEFAULT_CLOCK_HZ = 100.0


def register(subparsers) -> None:
    """Add the ``replay`` sub-command."""
    parser = subparsers.add_parser(
        'replay', help='run the model over the seat motion of a rosbag2 log (offline or live)',
        description='Offline (default): run the occupant model over the seat motion of LOG as '
                    'fast as the machine allows, print a summary and, with --out, write the '
                    'input and the occupant topics to a new MCAP in log time. --live: publish '
                    'the log into ROS at the recorded pace, for a node with use_sim_time.')
    parser.add_argument('log', type=Path, metavar='LOG',
                        help='a bag directory (metadata.yaml, split files read as one log), a '
                             'directory of storage files (read in name order), one .mcap, .db3 '
                             '(or .mcap.zstd, .db3.zstd) or ROS 1 .bag file, or a CSV with '
                             '--column or --columns')
    parser.add_argument('--topic', help='seat-motion topic (sensor_msgs/Imu, '
                        'geometry_msgs/AccelStamped or AccelWithCovarianceStamped); default: '
                        '/seat/imu, '
                        '/occupant/seat_input or the only such topic')
    parser.add_argument('--out', type=Path, metavar='OUT.mcap',
                        help='offline: write input and occupant topics here (never over LOG)')
    parser.add_argument('--overwrite', action='store_true', help='replace an existing OUT')
    parser.add_argument('--markers-rate', type=float, default=DEFAULT_MARKERS_HZ, metavar='HZ',
                        help='rate of /occupant/markers in OUT (default %(default)g, as the '
                             'node); 0 leaves them out')
    pace = parser.add_mutually_exclusive_group()
    pace.add_argument('--speed', type=float, metavar='X',
                      help='--live: play X times the recorded pace (default 1)')
    pace.add_argument('--max', action='store_true',
                      help='as fast as possible (what offline always does)')
    parser.add_argument('--live', action='store_true', help='publish into ROS instead')
    parser.add_argument('--clock', type=float, nargs='?', const=DEFAULT_CLOCK_HZ, metavar='HZ',
                        help=f'--live: publish /clock in log time (default {DEFAULT_CLOCK_HZ:g}'
                             ' Hz when given without a rate)')
    parser.add_argument('--delay', type=float, default=1.0, metavar='S',
                        help='--live: once subscribers are seen, wait S s more before the '
                             'first message, so their side of the match completes (default 1)')
    parser.add_argument('--subscribers', type=int, default=1, metavar='N',
                        help='--live: wait until each log topic has N matched subscriptions '
                             '(as ros2 topic pub --wait-matching-subscriptions), e.g. 2 for a '
                             'node and its recorder (default 1)')
    parser.add_argument('--publish', choices=('seat', 'all'), default='seat',
                        help='--live: only the seat-motion topic (default) or every topic')
    add_seat_options(parser)
    add_csv_options(parser)
    add_model_options(parser)
    add_exposure_option(parser)
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler: exit 0 when the log was replayed (problems are reported, not fatal)."""
    from seat_occupant_sim.bag.seat_log import SeatMotionError  # with the mcap reader: late
    try:
        if args.live:
            if args.subscribers < 1:
                raise _Usage(f'--subscribers must be at least 1, got {args.subscribers}')
            return _live(args)
        if args.speed is not None:
            raise _Usage('--speed applies to --live; offline replay always runs at full speed')
        return _offline(args)
    except (_Usage, SeatMotionError, InputError) as err:
        print(f'seat-occupant replay: {err}', file=sys.stderr)
        return 2
    except (FileExistsError, ValueError, OSError) as err:
        print(f'seat-occupant replay: {err}', file=sys.stderr)
        return 1
    except Terminated:                 # OUT, if any, is finalised with what was replayed
        print('seat-occupant replay: stopped (SIGTERM); OUT holds what was replayed',
              file=sys.stderr)
        return Terminated.status
    except KeyboardInterrupt:          # the same
        print('seat-occupant replay: interrupted', file=sys.stderr)
        return 130


class _Usage(Exception):
    """Options that do not go together."""


def _offline(args: argparse.Namespace) -> int:
    from seat_occupant_sim.offline.replay import ReplayOptions, run_replay

    if args.clock is not None or args.publish != 'seat':
        raise _Usage('--clock and --publish apply to --live')
    exposure = exposure_s(args)
    params, integration = load_model(args)
    bar = _progress_bar(args)
    try:
        with sigterm_as_interrupt():
            summary = run_replay(
                args.log, params, integration, **log_reading(args, args.log),
                options=ReplayOptions(out=args.out, overwrite=args.overwrite,
                                      **seat_options(args),
                                      markers_rate_hz=args.markers_rate,
                                      exposure_s=exposure),
                progress=bar.update_to if bar else None)
    finally:
        if bar:
            bar.close()
    print(json.dumps(summary.to_dict(), indent=2) if args.json else summary.format_text())
    return 0


def _live(args: argparse.Namespace) -> int:
    from seat_occupant_sim.bag.seat_log import SeatMotionLog
    from seat_occupant_sim.ros.bag_player import play

    if args.out is not None or args.exposure_hours is not None:
        raise _Usage('--out and --exposure-hours apply to offline replay')
    if log_reading(args, args.log).get('csv') is not None:
        raise _Usage('--live publishes a bag; a CSV is replayed offline')
    chosen = None
    if args.publish == 'seat':                      # raises at once if the summary shows
        chosen = SeatMotionLog(args.log, args.topic).topic    # no seat motion to publish
        if chosen is None and args.topic:           # no summary: known while streaming
            chosen = args.topic if args.topic.startswith('/') else '/' + args.topic

    def select(name: str, type_name: str) -> bool:
        if args.publish == 'all':
            return True
        return name == chosen if chosen else type_name in SEAT_TYPES

    speed = None if args.max else (args.speed or 1.0)
    stats, problems, stopped_by = play(str(args.log), select=select, speed=speed,
                                       clock_rate_hz=args.clock, settle_s=args.delay,
                                       subscribers=args.subscribers,
                                       report=lambda line: print(line, file=sys.stderr))
    result = {'log': str(args.log), 'published': stats.published,
              'clock_ticks': stats.clock_ticks, 'speed': speed,
              'log_duration_s': ((stats.last_log_time - stats.first_log_time) * 1e-9
                                 if stats.first_log_time is not None else 0.0),
              'worst_lateness_s': stats.behind_s, 'problems': problems}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        counts = ', '.join(f'{n} {c}' for n, c in stats.published.items()) or 'nothing'
        print(f'published {counts} over {result["log_duration_s"]:.3f} s of log'
              + (f', {stats.clock_ticks} /clock ticks' if args.clock else '')
              + f'; worst lateness {stats.behind_s * 1e3:.1f} ms')
        for problem in problems:
            print(f'problem: {problem}')
    if stopped_by is not None:
        return 128 + stopped_by                     # the shell's status of a stopping signal
    return 0 if stats.published else 2


def _progress_bar(args: argparse.Namespace):
    """A tqdm bar in log seconds on stderr (only on a terminal, and not with --no-progress)."""
    if args.no_progress or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    total = _log_duration(args.log)

    class Bar(tqdm):
        def update_to(self, done_s: float) -> None:
            self.update(max(0.0, done_s - self.n))

    return Bar(total=total, unit='s', unit_scale=False, desc='replay', file=sys.stderr,
               bar_format='{l_bar}{bar}| {n:.1f}/{total:.1f} s of log [{elapsed}<{remaining}]'
               if total else None)


def _log_duration(path: Path) -> float | None:
    """Log duration from metadata.yaml or the summary statistics, if the log has them."""
    from seat_occupant_sim.bag.log_files import MCAP, LogPathError, resolve_log
    from seat_occupant_sim.bag.scan import read_summary
    try:
        files = resolve_log(path)
    except LogPathError:
        return None
    if files.duration_s is not None or files.storage != MCAP or len(files.files) != 1:
        return files.duration_s
    summary = read_summary(files.files[0])
    stats = summary.statistics if summary else None
    return (stats.message_end_time - stats.message_start_time) * 1e-9 if stats else None
