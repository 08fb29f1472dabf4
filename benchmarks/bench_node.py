"""Live node at 200, 500 and 1000 Hz: achieved rate, period error, CPU use, overruns.

Starts the installed occupant_node (what `ros2 run` executes) with the shipped
YAML for each rate, listens from this process (another process than the node),
and prints one row per rate. Period error is measured twice: by the node itself
(its tick starts, from /diagnostics) and at this subscriber (arrival intervals, which
include DDS transport). CPU is the node process's user+system time over the run.
Overruns are the ticks that took longer than a period during the measured seconds;
'ref overruns' are those of stall_reference.py, a ROS-free loop with the node's tick
shape run alongside, i.e. the machine's own stalls (a shared machine stops a process now
and then).

With --state-rate HZ the node publishes occupant/state at HZ of model time (state.rate_hz)
instead of every tick, and the subscriber's period error is against 1/HZ. With --wake-rate
HZ the stepping thread wakes at HZ (stepping.wake_rate_hz) and runs the ticks due since
back to back: the node's own period error, tick time and overruns are then those of its
wake-ups, and the reference loop runs at the wake rate with the busy time of that many
ticks (REFERENCE_BUSY_US each), the node's wake-up shape.

    tools/ros_env.sh python benchmarks/bench_node.py [--seconds 30] [--rates 200,500,1000]
        [--state-rate 0] [--wake-rate 0]
"""

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy
from seat_occupant_msgs.msg import OccupantState

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
WARM_UP_S = 3.0
REFERENCE_BUSY_US = 150.0  # about the node's mean tick at 1 kHz


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, from /proc."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def numeric_values(status) -> dict:
    """The numeric key/values of a diagnostic status (text ones, e.g. scheduling, left out)."""
    values = {}
    for kv in status.values:
        try:
            values[kv.key] = float(kv.value)
        except ValueError:
            pass
    return values


def run(rate: float, seconds: float, listener, state_rate: float = 0.0,
        wake_rate: float = 0.0) -> dict:
    """One node at ``rate`` for ``seconds`` after warm-up; the figures."""
    ticks_per_wake = round(rate / wake_rate) if wake_rate else 1
    arrivals, diagnostics = [], []
    state_sub = listener.create_subscription(
        OccupantState, 'occupant/state', lambda m: arrivals.append(time.monotonic()),
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    diag_sub = listener.create_subscription(DiagnosticArray, '/diagnostics',
                                            diagnostics.append, 10)
    node = subprocess.Popen([str(NODE), '--ros-args', '--params-file',
                             str(ROOT / 'config' / 'occupant.yaml'), '-p',
                             f'publish_rate_hz:={rate}', '-p', 'log.ratios_period_s:=0.0',
                             '-p', f'state.rate_hz:={state_rate}',
                             '-p', f'stepping.wake_rate_hz:={wake_rate}',
                             '-p', f'state_qos_depth:={max(10, ticks_per_wake)}'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    start = time.monotonic()
    while time.monotonic() - start < 60 and len(arrivals) < 10:
        rclpy.spin_once(listener, timeout_sec=0.01)
    warm_end = time.monotonic() + WARM_UP_S
    while time.monotonic() < warm_end:
        rclpy.spin_once(listener, timeout_sec=0.01)
    arrivals.clear()
    diagnostics.clear()
    cpu0, t0 = cpu_seconds(node.pid), time.monotonic()
    reference = subprocess.Popen(
        [sys.executable, str(Path(__file__).with_name('stall_reference.py')),
         str(wake_rate or rate), str(REFERENCE_BUSY_US * ticks_per_wake), str(seconds)],
        stdout=subprocess.PIPE, text=True)
    while time.monotonic() - t0 < seconds:
        rclpy.spin_once(listener, timeout_sec=0.01)
    cpu1, t1 = cpu_seconds(node.pid), time.monotonic()
    reference_overruns = int(reference.communicate(timeout=30)[0].split()[1])
    node.send_signal(signal.SIGINT)
    node.wait(30)
    listener.destroy_subscription(state_sub)
    listener.destroy_subscription(diag_sub)
    intervals = np.diff(np.array(arrivals)) if len(arrivals) > 1 else np.zeros(1)
    error_ms = np.abs(intervals - 1.0 / (state_rate or rate)) * 1e3
    stepping = [numeric_values(s) for array in diagnostics for s in array.status
                if s.name.endswith('stepping')]
    return {
        'rate': rate, 'received_hz': len(arrivals) / (t1 - t0),
        'node_rate_hz': np.median([s['achieved_rate_hz'] for s in stepping]) if stepping else 0,
        'node_p50': np.median([s['period_error_p50_ms'] for s in stepping]) if stepping else 0,
        'node_p99': max((s['period_error_p99_ms'] for s in stepping), default=0),
        'node_max': max((s['period_error_max_ms'] for s in stepping), default=0),
        'sub_p50': np.percentile(error_ms, 50), 'sub_p99': np.percentile(error_ms, 99),
        'sub_max': error_ms.max(), 'cpu': 100 * (cpu1 - cpu0) / (t1 - t0),
        'tick_us': np.median([s['tick_time_mean_us'] for s in stepping]) if stepping else 0,
        'overruns': int(sum(s['overruns_in_window'] for s in stepping)) if stepping else -1,
        'ref_overruns': reference_overruns,
        'skipped_s': stepping[-1]['skipped_model_time_s'] if stepping else -1,
    }


def main() -> None:
    """Run each rate and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=30.0)
    parser.add_argument('--rates', default='200,500,1000')
    parser.add_argument('--state-rate', type=float, default=0.0,
                        help='state.rate_hz of the node, Hz (0: every tick)')
    parser.add_argument('--wake-rate', type=float, default=0.0,
                        help='stepping.wake_rate_hz of the node, Hz (0: every tick)')
    args = parser.parse_args()
    rclpy.init()
    listener = rclpy.create_node('bench_node_listener')
    print(f'{args.seconds:g} s per rate after {WARM_UP_S:g} s warm-up; '
          'period error |dt - T| in ms (node: worst 1 s window p99/max from /diagnostics; '
          'sub: arrival intervals here); occupant/state '
          + (f'at {args.state_rate:g} Hz' if args.state_rate else 'every tick')
          + (f'; the node wakes at {args.wake_rate:g} Hz' if args.wake_rate else ''))
    print(f'{"rate":>6} {"recv Hz":>8} {"node Hz":>8} {"node p50":>8} {"node p99":>8} '
          f'{"node max":>8} {"sub p50":>8} {"sub p99":>8} {"sub max":>8} {"CPU %":>6} '
          f'{"tick us":>7} {"overruns":>8} {"ref overruns":>12} {"skipped s":>9}')
    for rate in (float(r) for r in args.rates.split(',')):
        r = run(rate, args.seconds, listener, args.state_rate, args.wake_rate)
        print(f'{r["rate"]:6.0f} {r["received_hz"]:8.1f} {r["node_rate_hz"]:8.1f} '
              f'{r["node_p50"]:8.3f} {r["node_p99"]:8.3f} {r["node_max"]:8.3f} '
              f'{r["sub_p50"]:8.3f} {r["sub_p99"]:8.3f} {r["sub_max"]:8.3f} {r["cpu"]:6.1f} '
              f'{r["tick_us"]:7.0f} {r["overruns"]:8d} {r["ref_overruns"]:12d} '
              f'{r["skipped_s"]:9.4f}', flush=True)
    listener.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
