"""Substep comfort rated on a thread of its own, beside the model, for the offline engine.

The anti-alias filter and the meters are a large share of a replay (docs/performance.md has
the profile), run after each block of model steps on the one thread. The compiled kernels let
the GIL go, so a second thread can filter one block while the model steps the next. The
meters see the same rows in the same order as in line, so every figure is the one they would
give there: rows are copied on the way in (the driver reuses its row buffer), and whatever
reads the meters (``wait``) first lets the queued rows through. ``figures_at`` reads them on
the thread instead, at points inside a block, so the caller need not wait: the replay's OUT
takes a batch's comfort messages once the model has stepped the next batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Future

import numpy as np

from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
from seat_occupant_sim.in_order_thread import InOrderThread

QUEUED_BLOCKS = 4                   # jobs in flight at most: memory stays flat


class BackgroundComfort:
    """``update`` queues rows for ``meters``; ``wait`` returns the meters once all are in."""

    def __init__(self, meters: SubstepComfort) -> None:
        self.meters = meters
        self._thread = InOrderThread(self._run, QUEUED_BLOCKS, 'comfort', skipped=_fail)

    def update(self, rows: np.ndarray) -> None:
        self._thread.submit(np.array(rows))

    def figures_at(self, rows: np.ndarray, cuts: Sequence[int]) -> Future:
        """Queue ``rows`` and read the meters' figures after rows[:cut] for each of ``cuts``
        (ascending); a Future of the list, set on the thread (or with its failure)."""
        future: Future = Future()
        self._thread.submit((np.array(rows), list(cuts), future))
        return future

    def wait(self) -> SubstepComfort:
        """The meters, with every row queued so far in them (a failure there is raised)."""
        self._thread.drain()
        return self.meters

    def close(self) -> None:
        """Meter what is queued and end the thread."""
        self._thread.stop()

    def _run(self, job) -> None:
        if isinstance(job, np.ndarray):
            self.meters.update(job)
            return
        rows, cuts, future = job
        try:
            figures, done = [], 0
            for cut in cuts:
                self.meters.update(rows[done:cut])
                figures.append(self.meters.figures())
                done = cut
            self.meters.update(rows[done:])
        except BaseException as error:
            future.set_exception(error)
            raise
        future.set_result(figures)


def _fail(job, error: BaseException) -> None:
    """A job not run after a failure: its Future hears of the failure."""
    if not isinstance(job, np.ndarray):
        job[2].set_exception(error)
