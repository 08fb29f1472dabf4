"""SteppingThread: ticks at its period on absolute deadlines, re-timed and stopped cleanly;
under SCHED_FIFO when asked and permitted."""

import errno
import os
import threading
import time

from seat_occupant_sim.ros.pacing import fifo_for_this_thread, SteppingThread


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


def test_realtime_priority_is_taken_by_the_stepping_thread_alone_or_refused_with_the_reason():
    ticks = []
    pacer = SteppingThread(0.01, lambda: ticks.append(os.sched_getscheduler(0)),
                           threading.RLock(), realtime_priority=5)
    time.sleep(0.2)
    pacer.stop()
    policy = os.SCHED_FIFO if pacer.scheduling.granted else os.SCHED_OTHER
    assert ticks and set(ticks) == {policy}, (pacer.scheduling, set(ticks))
    assert os.sched_getscheduler(0) == os.SCHED_OTHER, 'the caller keeps its scheduling'
    if not pacer.scheduling.granted:      # e.g. a container without CAP_SYS_NICE
        assert 'refused' in pacer.scheduling.describe()


def test_a_refused_realtime_priority_leaves_the_thread_stepping_and_says_why():
    def refuse(*_):
        raise PermissionError(errno.EPERM, 'Operation not permitted')
    ticks = []
    pacer = SteppingThread(0.01, lambda: ticks.append(1), threading.RLock(),
                           realtime_priority=10, set_scheduler=refuse)
    time.sleep(0.2)
    pacer.stop()
    assert ticks
    assert not pacer.scheduling.granted
    assert pacer.scheduling.describe() == (
        'normal (SCHED_FIFO 10 refused: Operation not permitted; needs CAP_SYS_NICE or an '
        'rtprio limit (ulimit -r))')
    assert fifo_for_this_thread(0, refuse).describe() == 'normal'
