"""Substep comfort rated on a thread of its own, beside the model, for the offline engine.

The anti-alias filter and the meters are a fifth of a replay, run after each block of model
steps on the one thread (docs/performance.md). The compiled kernels let the GIL go, so a
second thread can filter one block while the model steps the next. The meters see the same
rows in the same order as in line, so every figure is the one they would give there: rows are
copied on the way in (the driver reuses its row buffer), and whatever reads the meters
(``wait``) first lets the queued rows through.
"""

from __future__ import annotations

import queue
import threading

import numpy as np

from seat_occupant_sim.comfort.substep_comfort import SubstepComfort

QUEUED_BLOCKS = 4                   # rows in flight at most: memory stays flat


class BackgroundComfort:
    """``update`` queues rows for ``meters``; ``wait`` returns the meters once all are in."""

    def __init__(self, meters: SubstepComfort) -> None:
        self.meters = meters
        self._queue: queue.Queue = queue.Queue(QUEUED_BLOCKS)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name='comfort', daemon=True)
        self._thread.start()

    def update(self, rows: np.ndarray) -> None:
        self._raise()
        self._queue.put(np.array(rows))

    def wait(self) -> SubstepComfort:
        """The meters, with every row queued so far in them."""
        self._queue.join()
        self._raise()
        return self.meters

    def close(self) -> None:
        """Stop the thread (rows still queued are metered first)."""
        self._queue.put(None)
        self._thread.join()

    def _run(self) -> None:
        while True:
            rows = self._queue.get()
            try:
                if rows is None:
                    return
                if self._error is None:
                    self.meters.update(rows)
            except BaseException as error:          # handed to the caller at its next call
                self._error = error
            finally:
                self._queue.task_done()

    def _raise(self) -> None:
        if self._error is not None:
            raise self._error
