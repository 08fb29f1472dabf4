"""One thread that runs jobs in the order they were handed over, for a producer that goes on.

The MCAP writer compresses and writes its chunks on one, the offline engine rates comfort on
another beside the model: work whose order matters and whose caller must not lose a failure.
A failure is kept and raised to the producer at its next hand-over and ``drain``; the jobs
after it are not run, but handed to ``skipped`` with it (a job someone waits on must hear why).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable


class InOrderThread:
    """``submit`` queues a job for ``run`` (at most ``depth`` waiting); ``drain`` waits for all."""

    def __init__(self, run: Callable[[object], None], depth: int, name: str,
                 skipped: Callable[[object, BaseException], None] | None = None) -> None:
        self._run_job = run
        self._skipped = skipped
        self._queue: queue.Queue = queue.Queue(depth)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, job: object) -> None:
        self._raise()
        self._queue.put(job)

    def drain(self) -> None:
        """Wait until every job handed over has run (or failed); raise its failure."""
        self._queue.join()
        self._raise()

    def stop(self) -> None:
        """Run what is queued and end the thread; a failure stays for ``drain`` to raise."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _run(self) -> None:
        while True:
            job = self._queue.get()
            try:
                if job is None:
                    return
                if self._error is None:
                    self._run_job(job)
                elif self._skipped is not None:
                    self._skipped(job, self._error)
            except BaseException as error:         # handed to the producer, not lost
                self._error = error
            finally:
                self._queue.task_done()

    def _raise(self) -> None:
        if self._error is not None:
            raise self._error
