"""A ROS-free loop shaped like the node's tick, to tell the machine's stalls from the node's.

Sleeps to absolute deadlines at RATE Hz and busy-waits BUSY_US of wall time each period
(the node's mean tick). A period whose busy part takes longer than the period is an
overrun that no code in the node could have avoided: the process was not running.
Prints the count when it gets SIGINT or after SECONDS.

    python benchmarks/stall_reference.py RATE BUSY_US SECONDS
"""

import signal
import sys
import time


def main() -> None:
    rate, busy_us, seconds = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
    period, busy = 1.0 / rate, busy_us * 1e-6
    stop = [False]
    signal.signal(signal.SIGINT, lambda *_: stop.__setitem__(0, True))
    overruns = ticks = 0
    end = time.monotonic() + seconds
    deadline = time.monotonic()
    while not stop[0] and time.monotonic() < end:
        deadline += period
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        if time.monotonic() - deadline > 0.5 * period:
            deadline = time.monotonic()
        start = time.perf_counter()
        while time.perf_counter() - start < busy:
            pass
        overruns += time.perf_counter() - start > period
        ticks += 1
    print(f'{ticks} {overruns}', flush=True)


if __name__ == '__main__':
    main()
