"""Substep comfort rated on a thread of its own, beside the model, for the offline engine.

The anti-alias filter and the meters are a large share of a replay (docs/performance.md has
the profile), run after each block of model steps on the one thread. The compiled kernels let
the GIL go, so a second thread can filter one block while the model steps the next. The
meters see the same rows in the same order as in line, so every figure is the one they would
give there, and whatever reads the meters (``wait``) first lets the queued rows through. The
caller hands over what makes the rows, not the rows: they are put together on the thread
too (the offline driver's Substeps.rows), so the stepping thread only hands over arrays it
will not write again. ``figures_at`` reads the meters on the thread instead, at points
inside a block, so the caller need not wait: the replay's OUT takes a batch's comfort
messages once the model has stepped the next batch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np

from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
from seat_occupant_sim.in_order_thread import InOrderThread

QUEUED_BLOCKS = 4                   # jobs in flight at most: memory stays flat
Rows = Callable[[], np.ndarray]     # makes rows (n, channels), called on the thread


@dataclass(frozen=True)
class _Cuts:
    """A figures_at job: its rows, the cuts to read the meters at, the Future of the figures."""

    rows: Rows
    cuts: list[int]
    figures: Future


class BackgroundComfort:
    """``update`` queues rows for ``meters``; ``wait`` returns the meters once all are in."""

    def __init__(self, meters: SubstepComfort) -> None:
        self.meters = meters
        self._thread = InOrderThread(self._run, QUEUED_BLOCKS, 'comfort', skipped=_fail)

    def update(self, rows: Rows) -> None:
        """Queue the rows ``rows()`` makes on the thread."""
        self._thread.submit(rows)

    def figures_at(self, rows: Rows, cuts: Sequence[int]) -> Future:
        """Queue the rows ``rows()`` makes and read the meters' figures after rows[:cut] for
        each of ``cuts`` (ascending); a Future of the list, set on the thread (or with its
        failure)."""
        future: Future = Future()
        self._thread.submit(_Cuts(rows, list(cuts), future))
        return future

    def wait(self) -> SubstepComfort:
        """The meters, with every row queued so far in them (a failure there is raised)."""
        self._thread.drain()
        return self.meters

    def close(self) -> None:
        """Meter what is queued and end the thread."""
        self._thread.stop()

    def _run(self, job: Rows | _Cuts) -> None:
        if not isinstance(job, _Cuts):
            self.meters.update(job())
            return
        try:
            rows, figures, done = job.rows(), [], 0
            for cut in job.cuts:
                self.meters.update(rows[done:cut])
                figures.append(self.meters.figures())
                done = cut
            self.meters.update(rows[done:])
        except BaseException as error:
            job.figures.set_exception(error)
            raise
        job.figures.set_result(figures)


def _fail(job: Rows | _Cuts, error: BaseException) -> None:
    """A job not run after a failure: a Future waited on hears of the failure."""
    if isinstance(job, _Cuts):
        job.figures.set_exception(error)
