"""The fleet's ratings on Dask distributed: an embedded LocalCluster or an existing scheduler.

Each task is one log (rating.rate_log) and returns its row; rows come back as logs finish
(as_completed) and their futures are released at once, so neither the client nor a worker
holds more than the logs in flight. A worker plugin warms every worker once, when it joins:
it loads the compiled kernels of a replay (the AOT module, else numba's on-disk cache), so
no task pays for compilation and the per-log times are alike.

The embedded cluster runs with LOCAL_CONFIG: two of dask's defaults cost CPU that the
workers need on a small machine (benchmarks/bench_fleet.py): its malloc tuning of the workers
made each log cost 60 % more CPU, and its periodic checks and profiler took 0.14 of the two
cores with two workers idle. An existing cluster (--scheduler) keeps its own settings.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import dask
from distributed import Client, LocalCluster, WorkerPlugin, as_completed

from seat_occupant_sim.fleet.logs import LogFile
from seat_occupant_sim.fleet.rating import FleetSettings, empty_row, rate_log

LOOPBACK = '127.0.0.1'
LOCAL_CONFIG = {
    # Dask starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also pins glibc's mmap
    # threshold at 128 KiB: each sample block of a replay was then a fresh mmap the kernel
    # faults in and zeroes, system time spent on every log. Unset (None), the workers keep
    # glibc's own tuning, as a ``replay`` process has; memory stays flat.
    'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None,
    # Checks and profiles for a dashboard this cluster does not have, off or at a quarter to a
    # tenth of dask's rates: idle, they kept the client and every worker busy.
    'distributed.worker.profile.enabled': False,
    'distributed.admin.tick.interval': '200ms',
    'distributed.admin.system-monitor.interval': '2s',
    'distributed.worker.memory.monitor-interval': '1s',       # the nanny's memory-limit guard
}


class WarmUp(WorkerPlugin):
    """Load what every replay runs compiled, once per worker process (workers that join
    later get it too)."""

    name = 'seat-occupant-warm-up'

    def setup(self, worker) -> None:
        warm_up()


def warm_up() -> None:
    """Build a Simulator (loads advance: its one signature serves every parameter set) and
    run the ratio and comfort code of a replay on a few rows."""
    import numpy as np

    from seat_occupant_sim import contract
    from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
    from seat_occupant_sim.model import Simulator, model_from_options
    from seat_occupant_sim.model.running_ratios import RunningRatios
    from seat_occupant_sim.offline import replay  # noqa: F401  (the reader's imports, too)

    sim = Simulator(*model_from_options({}))
    ratios = RunningRatios(1.0)
    ratios.update(0.01, np.ones(10), np.ones((10, 6)))
    ratios.peak(), ratios.rms()
    meters = SubstepComfort(contract.DEFAULT_WEIGHTING, sim.dt, horizontal=True)
    meters.update(np.zeros((64, meters.channels)))
    meters.figures()


def default_workers() -> int:
    """One worker process per CPU this process may use."""
    return len(os.sched_getaffinity(0))


@contextmanager
def fleet_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[Client]:
    """A client of ``scheduler``, or of a LocalCluster of ``workers`` single-threaded worker
    processes on loopback, without dashboards, on free ports, with LOCAL_CONFIG (closed on
    exit); its workers warmed up."""
    if scheduler is not None:
        with Client(scheduler) as client:
            client.register_plugin(WarmUp())
            yield client
        return
    with dask.config.set(LOCAL_CONFIG), \
            LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                         processes=True, host=LOOPBACK, scheduler_port=0, dashboard_address=None,
                         worker_dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.register_plugin(WarmUp())
        yield client


def rate_on(client: Client, logs: Sequence[LogFile], settings: FleetSettings,
            on_row: Callable[[dict], None] | None = None) -> list[dict]:
    """Rate every log on the client's workers; rows in the order the logs finished.

    A task that does not come back (its worker died, the worker cannot import this package)
    gives a 'not_rated' row with the reason; the other logs go on.
    """
    futures = client.map(rate_log, logs, settings=settings, pure=False,
                         key=[f'rate-{i}-{os.path.basename(log.path)}'
                              for i, log in enumerate(logs)])
    log_of = {future.key: log for future, log in zip(futures, logs)}
    finished = as_completed(futures)
    del futures                            # as_completed drops each future once it is yielded
    rows = []
    for future in finished:
        try:
            row = future.result()
        except Exception as error:  # lost worker, cancelled, unpicklable...: the task's fault
            row = empty_row(log_of[future.key], settings, 'not_rated',
                            f'{type(error).__name__}: {error}')
        future.release()
        rows.append(row)
        if on_row is not None:
            on_row(row)
    return rows
