"""Items made on a thread of their own, a few ahead of the engine that consumes them.

Reading and decoding a log, and making its readings seat motion (the offline driver's
cleaning, seat position and levelling), are shares of an offline replay that wait for
nothing the model computes, and the compiled kernels let the GIL go while they step: on
other threads the next blocks are read and made ready while the model steps the current one. The blocks come out in their
order and a failure of the reader where it happened (after the blocks read before it); a
consumer that stops early stops the reader, and the reader's generator is closed on its own
thread (the one that ran it).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar('T')
_END = object()
_POLL_S = 0.1                   # how often a reader that is ahead looks whether to stop


def read_ahead(items: Iterable[T], depth: int, name: str = 'read_ahead') -> Iterator[T]:
    """``items``, produced on a thread at most ``depth`` ahead of this iterator."""
    handoff: queue.Queue = queue.Queue(depth)
    stop = threading.Event()

    def hand(entry) -> bool:
        while not stop.is_set():
            try:
                handoff.put(entry, timeout=_POLL_S)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        source = iter(items)
        try:
            for item in source:
                if not hand((item, None)):
                    return
            hand((_END, None))
        except BaseException as error:        # handed to the consumer, in its place
            hand((_END, error))
        finally:
            close = getattr(source, 'close', None)
            if close is not None:
                close()

    thread = threading.Thread(target=produce, name=name, daemon=True)
    thread.start()
    try:
        while True:
            item, error = handoff.get()
            if item is _END:
                if error is not None:
                    raise error
                return
            yield item
    finally:
        stop.set()
        thread.join()
