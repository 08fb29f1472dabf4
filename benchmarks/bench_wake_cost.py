"""What a tick costs after a pause: the case for stepping.wake_rate_hz. Prints figures,
asserts nothing.

The occupant node of config/occupant.yaml (states at 50 Hz, nobody listening) built in this
process, its stepping thread stopped, and its ticks run here on an injected clock: back to
back, then each after a sleep of PAUSE (0.2 to 20 ms), then after a busy wait of 5 ms (no
sleep: the time that passes, not the sleep, is what cools the tick). Then wake-ups of
several ticks (stepping.wake_rate_hz) after a sleep of their period. The figure is the
thread's CPU time per tick or wake-up, mean of --ticks.

    tools/ros_env.sh python benchmarks/bench_wake_cost.py [--rate 200] [--ticks 400]
"""

import argparse
import time
from pathlib import Path

import rclpy

from seat_occupant_sim.ros.occupant_node import OccupantNode

NS = 1_000_000_000
CONFIG = str(Path(__file__).resolve().parents[1] / 'config' / 'occupant.yaml')


def node_at(rate_hz: float, wake_hz: float) -> OccupantNode:
    """The node, started, with its stepping thread stopped and its clock in our hands."""
    rclpy.init(args=['bench_wake_cost', '--ros-args', '--params-file', CONFIG,
                     '-p', f'publish_rate_hz:={rate_hz}', '-p', 'state.rate_hz:=50.0',
                     '-p', 'log.ratios_period_s:=0.0', '-p', f'stepping.wake_rate_hz:={wake_hz}'])
    node = OccupantNode()
    deadline = time.monotonic() + 30.0
    while not node.started:
        if time.monotonic() > deadline:
            raise RuntimeError('the node did not start stepping within 30 s')
        time.sleep(0.01)
    node.pacer.stop()
    return node


def cpu_per_call_us(node: OccupantNode, period_ns: int, calls: int, pause_s: float,
                    busy: bool = False) -> float:
    """Thread CPU of ``calls`` wake-ups, each ``period_ns`` of clock on and after a pause."""
    clock = [node.pacer.now_ns()]
    node.pacer.now_ns = lambda: clock[0]
    total = 0
    for _ in range(calls):
        clock[0] += period_ns
        if busy:
            end = time.perf_counter() + pause_s
            while time.perf_counter() < end:
                pass
        elif pause_s:
            time.sleep(pause_s)
        started = time.thread_time_ns()
        with node.lock:
            node._on_tick()
        total += time.thread_time_ns() - started
    return total / calls / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rate', type=float, default=200.0, help='publish_rate_hz')
    parser.add_argument('--ticks', type=int, default=400)
    args = parser.parse_args()
    period_ns = round(NS / args.rate)
    node = node_at(args.rate, 0.0)
    cpu_per_call_us(node, period_ns, args.ticks, 0.0)                  # warm-up
    print(f'one tick at {args.rate:g} Hz, thread CPU after a pause:')
    for pause in (0.0, 0.0002, 0.001, 0.002, 0.005, 0.02):
        cost = cpu_per_call_us(node, period_ns, args.ticks, pause)
        print(f'  sleep {pause * 1e3:4.1f} ms: {cost:7.1f} us')
    cost = cpu_per_call_us(node, period_ns, args.ticks, 0.005, busy=True)
    print(f'  busy wait 5.0 ms: {cost:7.1f} us')
    node.destroy_node()
    rclpy.try_shutdown()
    for ticks in (4, 8):
        node = node_at(args.rate, args.rate / ticks)
        wake_ns = ticks * period_ns
        cpu_per_call_us(node, wake_ns, args.ticks // ticks, 0.0)     # warm-up
        cost = cpu_per_call_us(node, wake_ns, args.ticks // ticks, wake_ns / NS)
        print(f'wake-up of {ticks} ticks after a sleep of its period: {cost:7.1f} us '
              f'({cost / ticks:.1f} us a tick)')
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
