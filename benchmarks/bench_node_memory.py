"""Live node's resident memory and start-up: VmRSS, what is mapped, time to the first state.

Starts the installed occupant_node (what `ros2 run` executes) with the shipped YAML, times
from the process start to the first occupant/state message heard here (wall time, and the
node's CPU time by then, which a loaded machine changes less), lets it run, then
reads /proc/PID/status (VmRSS and its anonymous / file parts) and /proc/PID/smaps (the
resident share of llvmlite's library and of scipy.signal's extension modules, and whether
numba or llvmlite are mapped at all). Then it asks the node for one comfort prediction and
reads VmRSS again, of the node and of its prediction worker process. One row per run, then
the medians.

    tools/ros_env.sh python benchmarks/bench_node_memory.py [--runs 3] [--settle 3] [--jit]

--jit runs the node with SEAT_OCCUPANT_SIM_KERNELS=jit (numba's JIT kernels, cache warm).
"""

import argparse
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_msgs.srv import PredictComfort
from seat_occupant_sim.model import aot

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
GROUPS = {'llvmlite': '/llvmlite/', 'scipy.signal': '/scipy/signal/'}


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, from /proc."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def status_kb(pid: int) -> dict[str, int]:
    """The memory lines of /proc/PID/status, kB."""
    values = {}
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        key, _, rest = line.partition(':')
        if key in ('VmRSS', 'RssAnon', 'RssFile', 'VmHWM'):
            values[key] = int(rest.split()[0])
    return values


def mapped_rss_kb(pid: int) -> dict[str, int]:
    """Resident kB of the mappings whose path contains each GROUPS pattern (-1: not mapped)."""
    totals = dict.fromkeys(GROUPS, -1)
    path = ''
    for line in Path(f'/proc/{pid}/smaps').read_text().splitlines():
        fields = line.split()
        if not fields[0].endswith(':'):  # a mapping's header: address perms offset dev inode path
            path = fields[5] if len(fields) > 5 else ''
        elif fields[0] == 'Rss:':
            for name, pattern in GROUPS.items():
                if pattern in path:
                    totals[name] = max(totals[name], 0) + int(fields[1])
    return totals


def worker_pid(pid: int) -> int | None:
    """The node's prediction worker: its child that is not multiprocessing's resource
    tracker (listed under the thread that started it: every thread is read)."""
    for child in (c for task in Path(f'/proc/{pid}/task').iterdir()
                  for c in (task / 'children').read_text().split()):
        if 'resource_tracker' not in Path(f'/proc/{child}/cmdline').read_text():
            return int(child)
    return None


def after_prediction(listener, pid: int) -> tuple[int, int]:
    """(node, worker) VmRSS kB once the node has answered one 2 s prediction."""
    client = listener.create_client(PredictComfort, '/occupant_node/predict_comfort')
    request = PredictComfort.Request(sample_rate_hz=100.0, candidate_count=1,
                                     seat_acceleration=[0.0] * 201)
    future = client.call_async(request)
    end = time.monotonic() + 60
    while not future.done() and time.monotonic() < end:
        rclpy.spin_once(listener, timeout_sec=0.01)
    listener.destroy_client(client)
    worker = worker_pid(pid)
    if not (future.done() and future.result().success) or worker is None:
        return -1, -1
    return status_kb(pid)['VmRSS'], status_kb(worker)['VmRSS']


def kernel_kind(diagnostics: list) -> str:
    """What the node reports as its kernels ('?' if no diagnostics arrived)."""
    for array in reversed(diagnostics):
        for status in array.status:
            for kv in status.values:
                if kv.key == 'kernels':
                    return kv.value
    return '?'


def run(listener, settle_s: float, env: dict) -> dict:
    """One node: seconds to the first state, memory after ``settle_s`` more."""
    first, diagnostics = [], []
    state_sub = listener.create_subscription(
        OccupantState, 'occupant/state', lambda m: first or first.append(time.monotonic()),
        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    diag_sub = listener.create_subscription(DiagnosticArray, '/diagnostics',
                                            diagnostics.append, 10)
    start = time.monotonic()
    node = subprocess.Popen([str(NODE), '--ros-args', '--params-file',
                             str(ROOT / 'config' / 'occupant.yaml'), '-p',
                             'log.ratios_period_s:=0.0'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, env=env)
    while not first and time.monotonic() - start < 60:
        rclpy.spin_once(listener, timeout_sec=0.005)
    cpu = cpu_seconds(node.pid)
    end = time.monotonic() + settle_s
    while time.monotonic() < end:
        rclpy.spin_once(listener, timeout_sec=0.01)
    memory = status_kb(node.pid)
    mapped = mapped_rss_kb(node.pid)
    node_after, worker = after_prediction(listener, node.pid)
    node.send_signal(signal.SIGINT)
    node.wait(30)
    listener.destroy_subscription(state_sub)
    listener.destroy_subscription(diag_sub)
    return {'first_s': first[0] - start if first else float('nan'), 'cpu_s': cpu,
            **memory, **mapped, 'node_after': node_after, 'worker': worker,
            'kernels': kernel_kind(diagnostics)}


def megabytes(kb: int) -> str:
    return 'absent' if kb < 0 else f'{kb / 1024:.1f}'


def main() -> None:
    """Run the node ``--runs`` times and print one row each, then the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--settle', type=float, default=3.0,
                        help='seconds of running after the first state before measuring')
    parser.add_argument('--jit', action='store_true', help="force numba's JIT kernels")
    args = parser.parse_args()
    env = dict(os.environ, **({aot.FORCE_JIT_ENV: 'jit'} if args.jit else {}))
    rclpy.init()
    listener = rclpy.create_node('bench_node_memory_listener')
    print(f'config/occupant.yaml; memory {args.settle:g} s after the first state, MB '
          '(llvmlite, scipy.signal: resident part of their mapped libraries; node+pred, '
          'worker: VmRSS of the node and of its prediction worker after one prediction)')
    print(f'{"first state s":>13} {"CPU s":>6} {"VmRSS":>7} {"anon":>7} {"file":>7} '
          f'{"llvmlite":>8} {"scipy.signal":>12} {"node+pred":>9} {"worker":>7}  kernels')
    rows = []
    for _ in range(args.runs):
        r = run(listener, args.settle, env)
        rows.append(r)
        print(f'{r["first_s"]:13.3f} {r["cpu_s"]:6.2f} {megabytes(r["VmRSS"]):>7} '
              f'{megabytes(r["RssAnon"]):>7} {megabytes(r["RssFile"]):>7} '
              f'{megabytes(r["llvmlite"]):>8} '
              f'{megabytes(r["scipy.signal"]):>12} {megabytes(r["node_after"]):>9} '
              f'{megabytes(r["worker"]):>7}  {r["kernels"]}', flush=True)

    def median(key):
        return float(np.median([r[key] for r in rows]))
    print(f'median: first state {median("first_s"):.3f} s ({median("cpu_s"):.2f} s CPU), '
          f'VmRSS {median("VmRSS") / 1024:.1f} MB; after a prediction (node+pred): node '
          f'{median("node_after") / 1024:.1f} MB, its prediction worker '
          f'{median("worker") / 1024:.1f} MB')
    listener.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
