"""The fleet's ratings on Dask distributed: an embedded LocalCluster or an existing scheduler.

Each task is one log (rating.rate_log) and returns its row; rows come back as logs finish
(as_completed) and their futures are released at once, so neither the client nor a worker
holds more than the logs in flight. A worker plugin warms every worker once, when it joins:
it loads the compiled model kernel (numba's on-disk cache, ~0.5 s a process) and the other
numba kernels of a replay, so no task pays for compilation and the per-log times are alike.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

from distributed import Client, LocalCluster, WorkerPlugin, as_completed

from seat_occupant_sim.fleet.logs import LogFile
from seat_occupant_sim.fleet.rating import FleetSettings, empty_row, rate_log

LOOPBACK = '127.0.0.1'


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
    processes on loopback, without dashboards, on free ports (closed on exit); its workers
    warmed up."""
    if scheduler is not None:
        with Client(scheduler) as client:
            client.register_plugin(WarmUp())
            yield client
        return
    with LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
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
