"""Benchmark of fleet rating on Dask: prints figures, asserts nothing.

100 generated logs (1 kHz sensor_msgs/Imu, 1 minute each, a random ride of its own each) are
rated on a LocalCluster of 1 and then 2 worker processes, as ``seat-occupant fleet`` does
(``--repeat`` runs the pair again). The cluster's start-up and warm-up are timed apart: a
first batch of 10 logs runs before the clock starts. Figures per cluster: logs per second;
per worker the logs it rated, its CPU time per log and the share of a core it got, its
resident memory as the logs go by (after the 10th, then each quarter of its logs) and its
peak (memory flat?), the numba signatures it holds after the first batch and after the rest
(no compiling per task);
the CPU this process (scheduler, nannies, client) spent per log; and the machine: load
average, CPU busy on all cores from /proc/stat, how much of it was not this benchmark, and
the share of time runnable tasks waited for a CPU (/proc/pressure/cpu).

Logs per second = cores the workers got / CPU per log, so the 2/1 speed-up splits into what
the machine gave (cores) and what the product costs (CPU per log): the last lines print both,
after the fleet's logs per second per core over one replay's (1 worker: a log at a time).

    python benchmarks/bench_fleet.py [--logs 100] [--minutes 1] [--repeat 1] [--dir DIR]

The logs are written once into DIR (default: a folder in the temp directory, kept for the
next run). The machine may be shared: figures vary from run to run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from distributed import WorkerPlugin

from seat_occupant_sim.fleet.cluster import fleet_client, rate_on
from seat_occupant_sim.fleet.logs import find_logs
from seat_occupant_sim.fleet.rating import FleetSettings
from seat_occupant_sim.model import model_from_options

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_replay import make_log  # noqa: E402  (a sibling script, not a package)

FIRST_BATCH = 10
PRESSURE = Path('/proc/pressure/cpu')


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


class MemoryTrace(WorkerPlugin):
    """Each worker's resident memory (MiB) after every log it rates; the tasks untouched."""

    name = 'bench-memory-trace'

    def setup(self, worker) -> None:
        import psutil
        self.process, self.rss = psutil.Process(), []

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish == 'memory' and str(key).startswith('rate-'):
            self.rss.append(self.process.memory_info().rss / 2**20)


def _trace(dask_worker) -> list[float]:
    return dask_worker.plugins[MemoryTrace.name].rss


def _usage(dask_worker) -> dict:
    """The worker process now: peak resident memory (MiB), CPU time (s), tasks run, numba
    signatures compiled in it, and whether it runs the AOT kernels."""
    import resource

    import psutil

    from seat_occupant_sim.model import aot
    process = psutil.Process()
    cpu = process.cpu_times()
    return {'peak': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            'cpu': cpu.user + cpu.system, 'system': cpu.system,
            'tasks': dask_worker.state.executed_count, 'signatures': _jit_signatures(),
            'aot': aot.status() == 'aot'}


def _jit_signatures() -> int:
    """Compiled signatures of every numba dispatcher in this package's loaded modules."""
    if 'numba' not in sys.modules:
        return 0
    from numba.core.registry import CPUDispatcher
    found = {id(value): len(value.signatures) for name, module in list(sys.modules.items())
             if name.startswith('seat_occupant_sim') and module is not None
             for value in vars(module).values() if isinstance(value, CPUDispatcher)}
    return sum(found.values())


@dataclass
class Machine:
    """Counters of the whole machine and of this process, read before and after a run."""

    busy: int           # /proc/stat ticks of all CPUs not idle (user, system, steal, ...)
    total: int
    stalled_us: int     # /proc/pressure/cpu 'some' total: time runnable tasks waited for a CPU
    own_cpu: float      # this process: scheduler, nannies, client
    load: float

    @classmethod
    def read(cls) -> Machine:
        ticks = [int(v) for v in Path('/proc/stat').read_text().split('\n')[0].split()[1:]]
        idle = ticks[3] + ticks[4]                            # idle, iowait
        total = sum(ticks[:8])                                # guest is counted in user
        stalled = (int(PRESSURE.read_text().split()[4].split('=')[1])
                   if PRESSURE.exists() else -1)
        own = os.times()
        return cls(total - idle, total, stalled, own.user + own.system, os.getloadavg()[0])


@dataclass
class Run:
    workers: int
    speed: float              # logs/s
    cores: float              # cores the workers got, on average
    cpu_per_log: float        # worker CPU s per log


def bench(workers: int, first, rest, settings) -> Run:
    """Rate a first batch, then the fleet; print the figures."""
    started = time.perf_counter()
    with fleet_client(workers=workers) as client:
        client.wait_for_workers(workers)
        startup_s = time.perf_counter() - started
        client.register_plugin(MemoryTrace())
        rate_on(client, first, settings)
        after_first = client.run(_usage)
        machine_before = Machine.read()
        started = time.perf_counter()
        rows = rate_on(client, rest, settings)
        elapsed = time.perf_counter() - started
        machine_after = Machine.read()
        after_all = client.run(_usage)
        traces = client.run(_trace)
    bad = [r for r in rows if r['status'] != 'ok']
    cpu_s = sum(after_all[a]['cpu'] - after_first[a]['cpu'] for a in after_all)
    own_s = machine_after.own_cpu - machine_before.own_cpu
    run = Run(workers, len(rest) / elapsed, cpu_s / elapsed, cpu_s / len(rows))
    log_s = sum(r['duration_s'] or 0.0 for r in rows)
    replay_s = sum(r['wall_s'] or 0.0 for r in rows)
    print(f'{workers} worker(s): cluster start-up {startup_s:.1f} s; {len(rest)} logs in '
          f'{elapsed:.1f} s = {run.speed:.2f} logs/s ({log_s / elapsed:.0f}x real time); '
          f'busy share of the workers {replay_s / (elapsed * workers):.0%}; worker CPU per log '
          f'{run.cpu_per_log:.3f} s; the workers got {run.cores:.2f} cores'
          + (f'; {len(bad)} logs without figures: {bad[0]["error"]}' if bad else ''))
    for address in sorted(after_all):
        one, end = after_first[address], after_all[address]
        tasks = end['tasks'] - one['tasks']
        cpu = end['cpu'] - one['cpu']
        per_log = f'{cpu / tasks:.3f} s ({(end["system"] - one["system"]) / tasks:.3f} system)'
        print(f'  worker {address}: {tasks} logs, CPU {per_log if tasks else "-"} a log, '
              f'{cpu / elapsed:.0%} of a core; {_memory(traces[address])}, peak '
              f'{end["peak"]:.0f} MiB; numba signatures {one["signatures"]} then '
              f'{end["signatures"]} ({"AOT kernels" if end["aot"] else "JIT kernels"})')
    _print_machine(machine_before, machine_after, elapsed, (cpu_s + own_s) / elapsed,
                   own_s / len(rows))
    return run


def _memory(trace: list[float]) -> str:
    """Resident memory after the 10th log, then after each quarter of the worker's logs."""
    if not trace:
        return 'no logs'
    counts = sorted({min(FIRST_BATCH, len(trace)),
                     *(round(len(trace) * q / 4) for q in (1, 2, 3, 4))} - {0})
    return ('resident after ' + ' / '.join(map(str, counts)) + ' logs: '
            + ' / '.join(f'{trace[n - 1]:.0f}' for n in counts) + ' MiB')


def _print_machine(before: Machine, after: Machine, elapsed: float, ours: float,
                   own_per_log: float) -> None:
    cpus = len(os.sched_getaffinity(0))
    share = (after.busy - before.busy) / (after.total - before.total)
    waited = (after.stalled_us - before.stalled_us) / 1e6 / elapsed
    stalled = (f'; runnable tasks waited for a CPU {waited:.0%} of the time'
               if before.stalled_us >= 0 else '')
    print(f'  this process (scheduler, nannies, client): {own_per_log:.3f} s CPU a log; '
          f'machine: load average {before.load:.1f} -> {after.load:.1f}, CPU busy '
          f'{share * cpus:.2f} of {cpus} cores, of which this benchmark {ours:.2f}, other '
          f'processes {max(share * cpus - ours, 0.0):.2f}{stalled}')


def compare(one: Run, two: Run) -> None:
    """The speed-up, split into what the machine gave and what a log cost."""
    cores, cost = two.cores / one.cores, one.cpu_per_log / two.cpu_per_log
    cpus = len(os.sched_getaffinity(0))
    print(f'fleet per core / one replay: {two.speed / cpus:.2f} / {one.speed:.2f} logs/s = '
          f'{two.speed / cpus / one.speed:.2f}x (target 1.5x: a core rates more logs in a '
          'fleet than one replay at a time does; one replay already runs its reading, comfort '
          'and OUT on threads beside its model, so 1 worker gets more than a core)')
    print(f'2 workers / 1 worker: {two.speed / one.speed:.2f}x = cores the '
          f'workers got {two.cores:.2f} / {one.cores:.2f} = {cores:.2f}x (what the machine '
          f'gave; 2x with a core for each worker) x CPU per log {one.cpu_per_log:.3f} / '
          f'{two.cpu_per_log:.3f} s = {cost:.2f}x (what a log cost; 1x when a second worker '
          'adds no work, and it moves with the load on the shared caches)')
    if cores < 1.7:
        print(f'  the machine limited this run: the 2 workers got {two.cores:.2f} cores, '
              f'{one.cores:.2f} for 1; other processes held the rest')
    elif cores > 2.0:
        print(f'  the machine favoured the 2 workers: they got {two.cores:.2f} cores, 1 got '
              f'{one.cores:.2f} (less of it in use by others), so the speed-up overstates')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--logs', type=int, default=100)
    parser.add_argument('--minutes', type=float, default=1.0)
    parser.add_argument('--repeat', type=int, default=1, help='runs of the 1/2-worker pair')
    parser.add_argument('--dir', type=Path,
                        default=Path(tempfile.gettempdir()) / 'seat_occupant_bench_fleet')
    args = parser.parse_args()
    make_fleet(args.dir, args.logs + FIRST_BATCH, args.minutes)
    logs = [log for log in find_logs([args.dir])
            if log.path.endswith(f'_{args.minutes:g}min.mcap')][:args.logs + FIRST_BATCH]
    first, rest = logs[-FIRST_BATCH:], logs[:-FIRST_BATCH]
    params, integration = model_from_options({})
    settings = FleetSettings(params, integration)
    ratios = []
    for _ in range(args.repeat):
        one = bench(1, first, rest, settings)
        two = bench(2, first, rest, settings)
        compare(one, two)
        ratios.append(two.speed / one.speed)
    if len(ratios) > 1:
        print(f'speed-ups over {len(ratios)} runs: ' + ', '.join(f'{r:.2f}x' for r in ratios)
              + f'; median {statistics.median(ratios):.2f}x')


if __name__ == '__main__':
    main()
