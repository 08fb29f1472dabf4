"""``seat-occupant fleet``: every log of a fleet replayed on Dask, one table row per log.

Each row is the log's ``seat-occupant replay --json`` summary, flattened (columns in
docs/fleet.md). Logs already in --out with the same size, modification time and settings are
not rated again unless --force; rows of logs not named this time stay in the table.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from seat_occupant_sim.cli.inputs import (add_csv_options, add_model_options, add_seat_options,
                                          csv_format, InputError, load_model, seat_options)
from seat_occupant_sim.cli.terminate import sigterm_as_interrupt, Terminated

PROG = 'seat-occupant fleet'


def register(subparsers) -> None:
    """Add the ``fleet`` sub-command."""
    parser = subparsers.add_parser(
        'fleet', help='replay every log of a fleet on Dask and tabulate the ratings',
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('paths', nargs='+', type=Path, metavar='PATH',
                        help='a log (.mcap, .db3, .bag, .mcap.zstd, .db3.zstd; a CSV with '
                             '--column or --columns), a bag folder (with metadata.yaml) or a '
                             'folder searched for them')
    parser.add_argument('--out', type=Path, required=True, metavar='RESULTS.parquet',
                        help='the table (Parquet); read first, to skip logs already rated')
    parser.add_argument('--csv', type=Path, metavar='RESULTS.csv', help='the table as CSV too')
    parser.add_argument('--plot', type=Path, metavar='FLEET.png',
                        help='head a_w against seat a_w per log, and head peak AR histogram')
    where = parser.add_mutually_exclusive_group()
    where.add_argument('--scheduler', metavar='ADDRESS',
                       help='an existing Dask scheduler, e.g. tcp://host:8786 (its workers '
                            'need this package and the logs at the same paths)')
    where.add_argument('--workers', type=int, metavar='N',
                       help='worker processes of the local cluster (default: one per CPU)')
    parser.add_argument('--topic', help='seat-motion topic (default as replay: /seat/imu, '
                        '/occupant/seat_input or the only such topic)')
    add_seat_options(parser, time_source=False)
    add_csv_options(parser)
    add_model_options(parser)
    parser.add_argument('--group-by', choices=('dir', 'date'), metavar='dir|date',
                        help='also print the daily vibration exposure of each group of logs '
                             '(their folder, or the UTC date of their first sample): partial '
                             'exposures combined as Directive 2002/44/EC does')
    parser.add_argument('--force', action='store_true', help='rate every log again')
    parser.add_argument('--json', action='store_true', help='print the table as JSON (with '
                        '--group-by: {"logs": table, "groups": daily exposures})')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler: 0 when the table is written (failed logs are rows, not an exit status)."""
    from seat_occupant_sim.fleet.logs import find_logs
    from seat_occupant_sim.model import ParameterError

    if args.workers is not None and args.workers < 1:
        return _fail('--workers must be at least 1', 2)
    try:
        settings = _settings(args)
        logs = find_logs(args.paths, csv=settings.csv is not None)
    except (ParameterError, OSError, InputError) as error:
        return _fail(error, 2)
    if not logs:
        return _fail(f'no logs (.mcap, .db3, .bag, compressed, bag folders'
                     f'{", CSV" if settings.csv else ""}) under '
                     f'{", ".join(map(str, args.paths))}', 2)
    try:
        with sigterm_as_interrupt():
            return _rate(args, settings, logs)
    except KeyboardInterrupt as stop:
        how = 'stopped (SIGTERM)' if isinstance(stop, Terminated) else 'interrupted'
        print(f'{PROG}: {how}; the logs rated so far are in {args.out}', file=sys.stderr)
        return Terminated.status if isinstance(stop, Terminated) else 130


def _settings(args: argparse.Namespace):
    from seat_occupant_sim.fleet.rating import FleetSettings
    from seat_occupant_sim.offline.replay import ReplayOptions
    from seat_occupant_sim import contract
    csv = csv_format(args)
    reading = {}                    # the replay's defaults stay out: rows rated before stay
    if args.axis != contract.DEFAULT_VERTICAL_AXIS:
        reading['axis'] = args.axis
    if args.keep_gravity:
        reading['remove_gravity'] = False
    seat = {key: value for key, value in seat_options(args).items()
            if value != getattr(ReplayOptions, key)}
    return FleetSettings(*load_model(args), args.topic, tuple(sorted(reading.items())), csv,
                         tuple(sorted(seat.items())))


def _rate(args: argparse.Namespace, settings, logs) -> int:
    from seat_occupant_sim.fleet.table import read_rows, write_rows

    earlier, note = read_rows(args.out)
    if note:
        print(f'{PROG}: {note}', file=sys.stderr)
    table = {row['path']: row for row in earlier}
    todo = [log for log in logs if args.force or not _still_rated(table.get(log.path), log,
                                                                  settings)]
    rows: list[dict] = []
    try:
        if todo:
            _run_cluster(args, settings, todo, rows)
    finally:
        table.update((row['path'], row) for row in rows)
        written = write_rows(list(table.values()), args.out, args.csv)
    failed = sum(row['status'] != 'ok' for row in rows)
    print(f'{PROG}: rated {len(rows)} logs ({failed} without figures), skipped '
          f'{len(logs) - len(todo)} already rated; {written.num_rows} rows in {args.out}'
          + (f' and {args.csv}' if args.csv else ''), file=sys.stderr)
    if args.plot:
        from seat_occupant_sim.fleet.plot import plot_fleet
        shown = plot_fleet(written.to_pylist(), args.plot)
        print(f'{PROG}: plotted {shown} logs to {args.plot}', file=sys.stderr)
    groups = None
    if args.group_by:
        from seat_occupant_sim.fleet.daily import daily_groups, format_groups
        groups = daily_groups(written.to_pylist(), args.group_by)
        if not args.json:
            print(format_groups(groups))
    if args.json:
        logs = [_json_ready(row) for row in written.to_pylist()]
        print(json.dumps(logs if groups is None else {'logs': logs, 'groups': groups},
                         indent=2, allow_nan=False))
    return 0


def _still_rated(row: dict | None, log, settings) -> bool:
    """Whether the table's row is for this very file and settings, and final."""
    return (row is not None and row['status'] != 'not_rated'
            and (row['size_bytes'], row['mtime_ns'], row['settings'])
            == (log.size_bytes, log.mtime_ns, settings.key))


def _run_cluster(args: argparse.Namespace, settings, todo, rows: list[dict]) -> None:
    from tqdm import tqdm

    from seat_occupant_sim.fleet.cluster import default_workers, fleet_client, rate_on

    show = not args.no_progress and sys.stderr.isatty()
    workers = min(args.workers or default_workers(), len(todo))   # no idle processes
    with tqdm(total=len(todo), unit='log', desc='fleet', file=sys.stderr,
              disable=not show) as bar, fleet_client(args.scheduler, workers) as client:
        def on_row(row: dict) -> None:
            rows.append(row)
            bar.update(1)
        rate_on(client, todo, settings, on_row)


def _json_ready(row: dict) -> dict:
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v
            for k, v in row.items()}


def _fail(error, status: int) -> int:
    print(f'{PROG}: {error}', file=sys.stderr)
    return status
