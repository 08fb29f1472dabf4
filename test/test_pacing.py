"""SteppingThread: ticks at its period on absolute deadlines, re-timed and stopped cleanly."""

import threading
import time

from seat_occupant_sim.ros.pacing import SteppingThread


def test_ticks_at_its_period_and_stops():
    ticks = []
    pacer = SteppingThread(0.01, lambda: ticks.append(time.monotonic()), threading.RLock())
    time.sleep(1.0)
    pacer.set_period(0.05)
    time.sleep(0.05)
    count = len(ticks)
    time.sleep(1.0)
    pacer.stop()
    stopped = len(ticks)
    time.sleep(0.2)
    assert 80 <= count <= 106  # ~100 at 100 Hz; this VM stalls now and then
    assert 15 <= stopped - count <= 21  # ~20 at 20 Hz
    assert len(ticks) == stopped, 'no tick after stop()'


def test_a_tick_waits_for_the_lock_and_none_runs_after_stop():
    lock = threading.RLock()
    ticks = []
    with lock:
        pacer = SteppingThread(0.005, lambda: ticks.append(1), lock)
        time.sleep(0.1)
        assert ticks == []
        pacer.stop(wait=False)
    pacer.stop()
    assert ticks == []
