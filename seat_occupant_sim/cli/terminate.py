"""SIGTERM stops a command that writes as Ctrl-C does, so what it made so far is kept.

Python's default for SIGTERM ends the process at once: a replay's OUT then lacks its last
batches and its summary, a fleet's table is never written. `timeout`, systemd, docker stop
and CI runners all send it. Raised as a KeyboardInterrupt, every path that already finalises
on Ctrl-C runs; a second SIGTERM while that runs is ignored (SIGKILL still ends it).
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator


class Terminated(KeyboardInterrupt):
    """SIGTERM while a command ran; exit with ``status``, as a shell reports the signal."""

    status = 128 + signal.SIGTERM


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block (on the main thread), SIGTERM raises Terminated."""
    def stop(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)      # finalising: not stopped twice
        raise Terminated()
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
