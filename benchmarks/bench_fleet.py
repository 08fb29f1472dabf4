"""Benchmark of fleet rating on Dask: prints figures, asserts nothing.

100 generated logs (1 kHz sensor_msgs/Imu, 1 minute each, a random ride of its own each) are
rated on a LocalCluster of 1 and then 2 worker processes, as ``seat-occupant fleet`` does.
Figures per cluster: start-up (cluster and warm-up), logs per second over the 100 logs,
speed-up of 2 workers over 1, and per worker the resident memory after a first batch of 10
logs, after the 100 more, and its peak (ru_maxrss), to show memory stays flat.

    python benchmarks/bench_fleet.py [--logs 100] [--minutes 1] [--dir DIR]

The logs are written once into DIR (default: a folder in the temp directory, kept for the
next run). The machine may be shared: figures vary from run to run.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path
import sys

import numpy as np

from seat_occupant_sim.fleet.cluster import fleet_client, rate_on
from seat_occupant_sim.fleet.logs import find_logs
from seat_occupant_sim.fleet.rating import FleetSettings
from seat_occupant_sim.model import model_from_options

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_replay import make_log  # noqa: E402  (a sibling script, not a package)

FIRST_BATCH = 10


def make_fleet(folder: Path, count: int, minutes: float) -> list[Path]:
    """The logs, written only where missing (a kept folder is reused)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / f'drive_{i:04d}_{minutes:g}min.mcap' for i in range(count)]
    missing = [p for p in paths if not p.exists()]
    if missing:
        started = time.perf_counter()
        for path in missing:
            seed = paths.index(path)      # each drive its own ride and severity
            make_log(path, minutes * 60.0, seed=seed,
                     scale=np.random.default_rng(seed).uniform(0.3, 2.0))
        print(f'wrote {len(missing)} logs to {folder} in {time.perf_counter() - started:.1f} s')
    return paths


def _usage(dask_worker) -> tuple[float, float, float]:
    """(resident now, peak resident) of the worker process, MiB, and its CPU time, s."""
    import resource

    import psutil
    process = psutil.Process()
    cpu = process.cpu_times()
    return (process.memory_info().rss / 2**20,
            resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, cpu.user + cpu.system)


def bench(workers: int, first, rest, settings) -> float:
    """Rate a first batch, then the fleet; print the figures; return logs per second."""
    started = time.perf_counter()
    with fleet_client(workers=workers) as client:
        client.wait_for_workers(workers)
        startup_s = time.perf_counter() - started
        rate_on(client, first, settings)
        after_first = client.run(_usage)
        started = time.perf_counter()
        rows = rate_on(client, rest, settings)
        elapsed = time.perf_counter() - started
        after_all = client.run(_usage)
    bad = [r for r in rows if r['status'] != 'ok']
    cpu_s = sum(after_all[a][2] - after_first[a][2] for a in after_all)
    speed = len(rest) / elapsed
    log_s = sum(r['duration_s'] or 0.0 for r in rows)
    replay_s = sum(r['wall_s'] or 0.0 for r in rows)
    print(f'{workers} worker(s): cluster start-up {startup_s:.1f} s; {len(rest)} logs in '
          f'{elapsed:.1f} s = {speed:.2f} logs/s ({log_s / elapsed:.0f}x real time); '
          f'replay time per log {replay_s / len(rows):.3f} s, busy share of the workers '
          f'{replay_s / (elapsed * workers):.0%}; worker CPU per log {cpu_s / len(rows):.3f} s '
          f'({cpu_s / (elapsed * workers):.0%} of a core per worker: the rest went to other '
          'processes on the machine)'
          + (f'; {len(bad)} logs without figures: {bad[0]["error"]}' if bad else ''))
    for address in sorted(after_all):
        now_first, _, _ = after_first[address]
        now_all, peak, _ = after_all[address]
        print(f'  worker {address}: resident {now_first:.0f} MiB after the first '
              f'{len(first)} logs, {now_all:.0f} MiB after {len(rest)} more; peak {peak:.0f} MiB')
    return speed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--logs', type=int, default=100)
    parser.add_argument('--minutes', type=float, default=1.0)
    parser.add_argument('--dir', type=Path,
                        default=Path(tempfile.gettempdir()) / 'seat_occupant_bench_fleet')
    args = parser.parse_args()
    make_fleet(args.dir, args.logs + FIRST_BATCH, args.minutes)
    logs = [log for log in find_logs([args.dir])
            if log.path.endswith(f'_{args.minutes:g}min.mcap')][:args.logs + FIRST_BATCH]
    first, rest = logs[-FIRST_BATCH:], logs[:-FIRST_BATCH]
    params, integration = model_from_options({})
    settings = FleetSettings(params, integration)
    one = bench(1, first, rest, settings)
    two = bench(2, first, rest, settings)
    print(f'2 workers / 1 worker: {two / one:.2f}x (target 1.7x; the machine has '
          f'{len(os.sched_getaffinity(0))} CPUs, shared)')


if __name__ == '__main__':
    main()
