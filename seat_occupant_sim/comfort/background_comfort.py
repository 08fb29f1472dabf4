"""Substep comfort rated on a thread of its own, beside the model, for the offline engine.

The anti-alias filter and the meters are a large share of a replay (docs/performance.md has
the profile), run after each block of model steps on the one thread. The compiled kernels let
the GIL go, so a second thread can filter one block while the model steps the next. The
meters see the same rows in the same order as in line, so every figure is the one they would
give there: rows are copied on the way in (the driver reuses its row buffer), and whatever
reads the meters (``wait``) first lets the queued rows through.
"""

from __future__ import annotations

import numpy as np

from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
from seat_occupant_sim.in_order_thread import InOrderThread

QUEUED_BLOCKS = 4                   # rows in flight at most: memory stays flat


class BackgroundComfort:
    """``update`` queues rows for ``meters``; ``wait`` returns the meters once all are in."""

    def __init__(self, meters: SubstepComfort) -> None:
        self.meters = meters
        self._thread = InOrderThread(meters.update, QUEUED_BLOCKS, 'comfort')

    def update(self, rows: np.ndarray) -> None:
        self._thread.submit(np.array(rows))

    def wait(self) -> SubstepComfort:
        """The meters, with every row queued so far in them (a failure there is raised)."""
        self._thread.drain()
        return self.meters

    def close(self) -> None:
        """Meter what is queued and end the thread."""
        self._thread.stop()
