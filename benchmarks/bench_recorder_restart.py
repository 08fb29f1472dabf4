"""Recorder restart of the live node: how soon after its recorder is killed (-9) the next
split file of the bag directory exists, and the time the node itself reports not recording.

Starts the installed occupant_node with the shipped YAML, recording a bag directory; once the
node's status names a recorder pid with its standby ready, kills that recorder and times (wall
time, this machine's load included) until drive_1.mcap exists; then waits for the node to
report the restart and reads its time_not_recording_s. One row per run, then the medians.
A wall-clock figure, so a benchmark: test_bag_node_bag_directory.py checks the restart itself.

    tools/ros_env.sh python benchmarks/bench_recorder_restart.py [--runs 3]
"""

import argparse
import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
STATUS = '/occupant_node: recorder process'


def wait(probe, executor, predicate, timeout_s: float, what: str) -> None:
    """Spin until ``predicate()``; RuntimeError after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError(f'timed out waiting for {what}')
        executor.spin_once(timeout_sec=0.02)


def one_run(probe, executor, directory: Path) -> tuple[float, float]:
    """(s from the kill to the next split file, the node's time_not_recording_s)."""
    latest: dict[str, str] = {}

    def on_diagnostics(array) -> None:
        for status in array.status:
            if status.name == STATUS:
                latest.clear()
                latest.update({kv.key: kv.value for kv in status.values},
                              _ok=status.level == DiagnosticStatus.OK)
    subscription = probe.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics,
                                             100)
    node = subprocess.Popen(
        [str(NODE), '--ros-args', '--params-file', str(ROOT / 'config' / 'occupant.yaml'),
         '-p', 'recording.enabled:=true', '-p', f'recording.path:={directory}/'],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait(probe, executor, lambda: latest.get('pid') and latest.get('standby') == 'ready',
             120, 'a recorder pid and its standby ready')
        os.kill(int(latest['pid']), signal.SIGKILL)
        killed_at = time.monotonic()
        wait(probe, executor, (directory / 'drive_1.mcap').exists, 60, 'the next split file')
        next_file_s = time.monotonic() - killed_at
        wait(probe, executor, lambda: latest.get('restarts') == '1' and latest['_ok'],
             60, 'the node reporting the restart')
        return next_file_s, float(latest['time_not_recording_s'])
    finally:
        node.send_signal(signal.SIGINT)
        node.wait(30)
        probe.destroy_subscription(subscription)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=3)
    args = parser.parse_args()
    rclpy.init()
    probe = rclpy.create_node('bench_recorder_restart')
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(probe)
    rows = []
    try:
        for run in range(args.runs):
            with tempfile.TemporaryDirectory() as folder:
                rows.append(one_run(probe, executor, Path(folder) / 'drive'))
            print(f'run {run + 1}: next split file {rows[-1][0]:.2f} s after the kill, '
                  f'node not recording {rows[-1][1]:.2f} s', flush=True)
    finally:
        probe.destroy_node()
        rclpy.try_shutdown()
    next_file, down = np.median(rows, axis=0)
    print(f'median: next split file {next_file:.2f} s after the kill, node not recording '
          f'{down:.2f} s')


if __name__ == '__main__':
    main()
