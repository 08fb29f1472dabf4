"""Python's garbage collector kept out of the node's ticks.

Python's collector runs whenever allocations trigger it, i.e. inside ticks, and a full
collection over the start-up objects lasts many ticks. So the start-up objects are frozen
out of collections, and the young generations are collected between ticks, once a
GC_PERIOD_S.
"""

import gc

from seat_occupant_sim.ros.output_schedule import never

GC_PERIOD_S = 1.0


def collect_between_ticks(node) -> None:
    """Freeze what start-up made, turn automatic collection off and (re)time the node's
    outputs, which then collect the young generations (schedule_collections)."""
    gc.freeze()
    gc.disable()
    with node.lock:
        node._start_timers()


def schedule_collections(outputs) -> None:
    """With automatic collection off, a collection of the young generations every
    GC_PERIOD_S between ticks, as one of the node's outputs."""
    if not gc.isenabled():
        outputs.set('gc', round(GC_PERIOD_S * 1e9), lambda: gc.collect(1), reads_model=never)
