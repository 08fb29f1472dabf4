"""Comfort prediction: core compute time, answers over DDS from a live node, and that node's
ticks while requests run.

1. predict_comfort in this process: the first call (imports numba, loads the compiled
   kernels), then 1 and 32 candidates of 10 s at 100 Hz (best, median; wall and the
   process's CPU time, all threads), beside a plain Simulator.advance of the same 10 s
   timed alternately with them: on a shared machine the ratios carry over, the milliseconds
   do not (docs/performance.md has the figures of past runs).
2. The installed occupant_node (shipped YAML, --rate Hz) answering ~/predict_comfort over
   DDS from this process: the first request's round trip (the node starts its prediction
   worker then, which loads numba and the kernel, unless prediction.warm_up), then
   round-trip latency p50/p99/max of --calls one-candidate requests and of --batch-calls
   requests of --batch-candidates (32), with the node's own compute_time_s, and the p99 over
   the median of a plain 10 s advance timed here after each call (the kernel's speed on this
   machine at that hour, so that the ratio carries over).
3. The node's stepping during a burst (batch requests back to back for --seconds) against
   a quiet window of the same length before it and one beside a busy loop at nice 19 (any
   background work, at the worker's priority): overruns, p99/max period error and tick
   times as the node counts them (/diagnostics, one report a second), and states received
   here, with benchmarks/stall_reference.py run alongside the burst (the machine's own
   stalls). Then the same from a second node whose stepping thread runs under SCHED_FIFO
   (stepping.realtime_priority; the node says whether it was granted), and first, for each
   node, the DDS round trips of section 2.

    tools/ros_env.sh python benchmarks/bench_predict.py [--calls 50] [--batch-calls 10]
        [--batch-candidates 32] [--rate 500] [--seconds 10] [--realtime-priority 10]
"""

import argparse
import contextlib
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy

from seat_occupant_msgs.msg import OccupantState
from seat_occupant_msgs.srv import PredictComfort
from seat_occupant_sim.model import load_config_file, Simulator
from seat_occupant_sim.prediction import predict_comfort

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
RATE_HZ = 100.0
SECONDS = 10.0


def candidates(count: int) -> np.ndarray:
    """count different 10 s ride-like candidates at 100 Hz (two tones each), m/s^2."""
    t = np.arange(round(SECONDS * RATE_HZ) + 1) / RATE_HZ
    return np.stack([1.5 * np.sin(2 * math.pi * (2.0 + 0.2 * c) * t)
                     + 0.5 * np.sin(2 * math.pi * (9.0 + 0.3 * c) * t) for c in range(count)])


def percentiles(values) -> str:
    v = np.asarray(values) * 1e3
    return (f'p50 {np.percentile(v, 50):7.1f}  p99 {np.percentile(v, 99):7.1f}  '
            f'max {v.max():7.1f} ms')


def timed(work) -> tuple[float, float]:
    """(wall, this process's CPU: every thread) seconds of work()."""
    wall, cpu = time.perf_counter(), time.process_time()
    work()
    return time.perf_counter() - wall, time.process_time() - cpu


def plain_advance():
    """A plain Simulator.advance of 10 s of still seat: the kernel alone, as a yardstick."""
    model = load_config_file(ROOT / 'config' / 'occupant.yaml')
    sim, still = Simulator(*model), np.zeros(2 * round(SECONDS / model[1].dt) + 1)
    return lambda: sim.advance(still)


def core_figures() -> None:
    model = load_config_file(ROOT / 'config' / 'occupant.yaml')
    first, _ = timed(lambda: predict_comfort(candidates(2), RATE_HZ, *model))
    print(f'core, first call (imports numba, loads the compiled kernels): {first:.2f} s')
    plain = plain_advance()
    for count, repeats in ((1, 20), (32, 5)):
        seats = candidates(count)
        runs, plains = [], []
        for _ in range(repeats):
            runs.append(timed(lambda: predict_comfort(seats, RATE_HZ, *model)))
            plains.append(timed(plain))
        wall, cpu = np.array(runs).T * 1e3
        plain_wall, plain_cpu = np.array(plains).T.min(axis=1) * 1e3
        print(f'core, {count:2d} x 10 s at 100 Hz: best {wall.min():7.1f} ms, median '
              f'{np.median(wall):7.1f} ms, CPU (all threads) best {cpu.min():7.1f} ms; a plain '
              f'10 s advance meanwhile {plain_wall:5.1f} ms, CPU {plain_cpu:5.1f} ms: ratio '
              f'{wall.min() / plain_wall:5.2f} wall, {cpu.min() / plain_cpu:5.2f} CPU')


class Client:
    """This process's side: the service client and listeners, spun by hand."""

    def __init__(self) -> None:
        self.node = rclpy.create_node('bench_predict_client')
        self.client = self.node.create_client(PredictComfort, '/occupant_node/predict_comfort')
        self.arrivals: list[float] = []
        self.reports: list[tuple[float, dict]] = []
        self.node.create_subscription(
            OccupantState, '/occupant/state', lambda m: self.arrivals.append(time.monotonic()),
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diagnostics, 10)

    def _diagnostics(self, array) -> None:
        for status in array.status:
            if status.name.endswith(': stepping'):
                self.reports.append((time.monotonic(),
                                     {kv.key: _number(kv.value) for kv in status.values}))

    def spin_until(self, done, timeout: float) -> None:
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                raise TimeoutError('timed out')
            rclpy.spin_once(self.node, timeout_sec=0.01)

    def call(self, request):
        """(round-trip s, response) of one request."""
        start = time.perf_counter()
        future = self.client.call_async(request)
        self.spin_until(future.done, 120)
        elapsed = time.perf_counter() - start
        if not future.result().success:
            raise RuntimeError(future.result().message)
        return elapsed, future.result()


def _number(text: str):
    try:
        return float(text)
    except ValueError:
        return text          # e.g. 'scheduling'


def request_of(seats: np.ndarray):
    return PredictComfort.Request(sample_rate_hz=RATE_HZ, candidate_count=seats.shape[0],
                                  seat_acceleration=seats.ravel().tolist())


def window(client: Client, seconds: float, work=None) -> dict:
    """The node's stepping figures over ``seconds`` (running ``work()`` meanwhile, if given)."""
    start = time.monotonic()
    first_state = len(client.arrivals)
    requests = 0
    while time.monotonic() - start < seconds:
        if work is not None:
            work()
            requests += 1
        else:
            rclpy.spin_once(client.node, timeout_sec=0.01)
    end = time.monotonic()
    client.spin_until(lambda: client.reports and client.reports[-1][0] > end + 1.0, 10)
    reports = [r for t, r in client.reports if start + 1.0 < t <= end + 1.0]
    return {'reports': len(reports), 'requests': requests,
            'overruns': sum(r['overruns_in_window'] for r in reports),
            'p99': max(r['period_error_p99_ms'] for r in reports),
            'max': max(r['period_error_max_ms'] for r in reports),
            'rate': np.mean([r['achieved_rate_hz'] for r in reports]),
            'tick_mean': np.mean([r['tick_time_mean_us'] for r in reports]) / 1e3,
            'tick_p99': max(r['tick_time_p99_us'] for r in reports) / 1e3,
            'states': (len(client.arrivals) - first_state) / (end - start)}


def background_window(client: Client, seconds: float) -> dict:
    """window() beside the reference background load: one busy Python loop at nice 19, as
    low a priority as the prediction worker's. What it costs the ticks is this machine's
    floor for any work on its other core (on the VM its two vCPUs slow each other)."""
    loop = subprocess.Popen(['nice', '-n', '19', sys.executable, '-c', 'while True: pass'])
    try:
        time.sleep(1.0)
        return window(client, seconds)
    finally:
        loop.kill()
        loop.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--calls', type=int, default=50)
    parser.add_argument('--batch-calls', type=int, default=10)
    parser.add_argument('--batch-candidates', type=int, default=32,
                        help='candidates in each batch request')
    parser.add_argument('--rate', type=float, default=500.0, help='node publish_rate_hz')
    parser.add_argument('--seconds', type=float, default=10.0, help='quiet and burst windows')
    parser.add_argument('--nice', type=int, default=None,
                        help="the node's prediction.nice (default: the shipped YAML's)")
    parser.add_argument('--realtime-priority', type=int, default=10,
                        help='stepping.realtime_priority of the second node run')
    args = parser.parse_args()
    if args.seconds < 2.0:
        parser.error('--seconds must be at least 2: the node reports its ticks once a second, '
                     'so a shorter window may hold no report')
    print('load average (1, 5, 15 min): ' + ', '.join(f'{v:.2f}' for v in os.getloadavg())
          + f' on {os.cpu_count()} cores')
    core_figures()
    rclpy.init()
    client = Client()
    # built once: what is timed is the node's answer, not this process building requests
    one, batch = request_of(candidates(1)), request_of(candidates(args.batch_candidates))
    try:
        for priority in (0, args.realtime_priority):
            with running_node(client, args.rate, priority, args.nice) as scheduling:
                print(f'node at {args.rate:g} Hz, stepping thread {scheduling}:')
                latencies(client, one, batch, args, plain_advance())
                print(f'  windows of {args.seconds:g} s (node\'s own counts; states = received '
                      'here per s):')
                stepping_windows(client, batch, args.batch_candidates, args.seconds,
                                 args.rate, priority)
    finally:
        client.node.destroy_node()
        rclpy.try_shutdown()


@contextlib.contextmanager
def running_node(client: Client, rate_hz: float, realtime_priority: int, nice: int | None):
    """The installed node with the shipped YAML (and prediction.nice, if given), running for
    3 s; gives its scheduling as it reports it."""
    overrides = [f'publish_rate_hz:={rate_hz}', 'log.ratios_period_s:=0.0',
                 f'stepping.realtime_priority:={realtime_priority}']
    if nice is not None:
        overrides.append(f'prediction.nice:={nice}')
    node = subprocess.Popen([str(NODE), '--ros-args', '--params-file',
                             str(ROOT / 'config' / 'occupant.yaml')]
                            + [arg for value in overrides for arg in ('-p', value)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        client.reports.clear()
        client.spin_until(client.client.service_is_ready, 60)
        client.spin_until(lambda: len(client.reports) >= 3, 60)    # running for 3 s
        yield client.reports[-1][1]['scheduling']
    finally:
        node.terminate()
        try:
            node.wait(20)
        except subprocess.TimeoutExpired:
            print('  the node did not stop within 20 s of SIGTERM: killed')
            node.kill()
            node.wait()


def latencies(client: Client, one, batch, args, plain) -> None:
    """Round trips of one-candidate and batch requests, each call followed by ``plain()`` (a
    plain 10 s advance in this process): the p99 over that advance's median carries over to
    a machine of another speed, the milliseconds do not."""
    first, _ = client.call(one)
    print(f'  over DDS, first request (the node starts its prediction worker, which loads '
          f'numba and the kernel; prediction.warm_up false): {first:.2f} s')
    for label, request, calls in (('1 candidate ', one, args.calls),
                                  (f'{args.batch_candidates} candidates', batch,
                                   args.batch_calls)):
        results, advances = [], []
        for _ in range(calls):
            results.append(client.call(request))
            advances.append(timed(plain)[0])
        trips = [r[0] for r in results]
        print(f'  over DDS, {label} x 10 s at 100 Hz, {calls} calls: round trip '
              f'{percentiles(trips)}; in the node '
              f'{percentiles([r[1].compute_time_s for r in results])}; round-trip p99 = '
              f'{np.percentile(trips, 99) / np.median(advances):.2f} x a plain 10 s advance '
              f'here between the calls (median {np.median(advances) * 1e3:.1f} ms)')


def stepping_windows(client: Client, batch, size: int, seconds: float, rate_hz: float,
                     priority: int) -> None:
    quiet = window(client, seconds)
    background = background_window(client, seconds)
    reference = subprocess.Popen(
        [sys.executable, str(Path(__file__).with_name('stall_reference.py')), str(rate_hz),
         f'{quiet["tick_mean"] * 1e3:.0f}', str(seconds), str(priority)],
        stdout=subprocess.PIPE, text=True)
    busy = window(client, seconds, lambda: client.call(batch))
    ticks, overruns = reference.communicate(timeout=seconds + 30)[0].split()
    for label, w in (('quiet', quiet), ('nice-19 loop', background), ('burst', busy)):
        print(f'    {label:12s}: {w["requests"]:3d} requests of {size}, achieved '
              f'{w["rate"]:6.1f} Hz, overruns {w["overruns"]:4.0f}, period error p99 (worst '
              f'1 s) {w["p99"]:6.2f} ms, max {w["max"]:6.2f} ms; tick time mean '
              f'{w["tick_mean"]:5.2f} ms, p99 (worst 1 s) {w["tick_p99"]:5.2f} ms; states '
              f'{w["states"]:6.1f}/s')
    print(f'    stall reference alongside the burst (stall_reference.py, the quiet tick mean, '
          f'the same scheduling): {overruns} overruns in {ticks} ticks')


if __name__ == '__main__':
    main()
