"""A ROS-free loop shaped like the node's tick, to tell the machine's stalls from the node's.

Runs the node's own pacer (SteppingThread: absolute deadlines at RATE Hz) with a tick that
busy-waits BUSY_US of wall time (the node's mean tick) and no ROS at all. A tick whose busy
part takes longer than the period is an overrun that no code in the node could have
avoided: the process was not running. Prints "ticks overruns" after SECONDS. PRIORITY (0
by default) runs it under SCHED_FIFO, as the node with stepping.realtime_priority.

    python benchmarks/stall_reference.py RATE BUSY_US SECONDS [PRIORITY]
"""

import sys
import threading
import time

from seat_occupant_sim.ros.pacing import SteppingThread


def main() -> None:
    rate, busy_us, seconds = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
    priority = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    period, busy = 1.0 / rate, busy_us * 1e-6
    counts = {'ticks': 0, 'overruns': 0}

    def tick() -> None:
        start = time.perf_counter()
        while time.perf_counter() - start < busy:
            pass
        counts['ticks'] += 1
        counts['overruns'] += time.perf_counter() - start > period

    pacer = SteppingThread(period, tick, threading.Lock(), realtime_priority=priority)
    time.sleep(seconds)
    pacer.stop()
    print(f'{counts["ticks"]} {counts["overruns"]}', flush=True)


if __name__ == '__main__':
    main()
