"""Benchmark of MCAP replay and recording: prints figures, asserts nothing.

1. Offline replay of a generated 1 kHz sensor_msgs/Imu log (default 10 minutes, plus a log a
   tenth as long to show whether memory grows with length): wall time, times faster than real
   time with and without the model's one-off start-up, peak resident memory of the replay
   process, and where the time goes (reading, driver + model, OUT writing).
2. Summary (comfort included) of a drive log with a 100 Hz IMU (default one hour, and a tenth
   of it for the memory comparison): times real time and peak RSS.
3. Recording at 1 kHz: this process publishes an Imu and an OccupantState-sized topic at 1 kHz
   to a recorder process for --record-seconds; messages published / recorded / dropped and
   the recorder's CPU share.

    python benchmarks/bench_replay.py [--minutes 10] [--drive-minutes 60] [--record-seconds 60]
        [--skip-replay] [--skip-drive] [--skip-record]

Each replay runs in a fresh process (peak RSS from wait4); the machine may be shared, so
figures vary from run to run. The in-run ratios divide by the time the replay itself spent in
``Simulator.advance``, so a load that changes between the model's measurement and the replay
does not move them; the main thread's CPU leaves out the OUT writer's chunk thread. Beside
them the main thread's time runnable but off a CPU (another thread had its core: Linux's
schedstat) and asleep (waiting on a queue or the GIL).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.bag.fixed_cdr import HeaderedLayout
from seat_occupant_sim.bag.writer import Ros2McapWriter

REPO = Path(__file__).resolve().parents[1]
T0_NS = 1_700_000_000_000_000_000
IMU_FIELDS = (('orientation', '<f8', 4), ('orientation_covariance', '<f8', 9),
              ('angular_velocity', '<f8', 3), ('angular_velocity_covariance', '<f8', 9),
              ('linear_acceleration', '<f8', 3), ('linear_acceleration_covariance', '<f8', 9))
DOMAIN = 159
MODEL_US = [math.nan]                # substep_us() of this run, set by main()


def make_log(path: Path, seconds: float, rate_hz: float = 1000.0, seed: int = 0,
             scale: float = 1.0) -> int:
    """An Imu log of a random ride (band-limited noise, ``scale`` m/s^2 rms) plus gravity."""
    layout = HeaderedLayout('imu_link', IMU_FIELDS)
    rng = np.random.default_rng(seed)
    count = int(seconds * rate_hz)
    with Ros2McapWriter(path, overwrite=True) as writer:
        channel = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
        for start in range(0, count, 10_000):
            n = min(10_000, count - start)
            k = np.arange(start, start + n)
            stamps = T0_NS + (k * 1e9 / rate_hz).astype(np.int64)
            z = contract.GRAVITY_M_S2 + scale * np.convolve(
                rng.normal(size=n + 20), np.ones(21) / np.sqrt(21), 'valid')
            linear = np.column_stack((np.zeros(n), np.zeros(n), z))
            zeros9 = np.zeros((n, 9))
            rows = layout.encode(stamps, orientation=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
                                 orientation_covariance=zeros9,
                                 angular_velocity=np.zeros((n, 3)),
                                 angular_velocity_covariance=zeros9,
                                 linear_acceleration=linear,
                                 linear_acceleration_covariance=zeros9)
            writer.write_rows([channel], [rows], stamps + 250_000)
    return count


REPLAY_SCRIPT = '''
import json, sys, threading, time, warnings
warnings.simplefilter('ignore')
from pathlib import Path
from seat_occupant_sim.offline.replay import ReplayOptions, run_replay
from seat_occupant_sim.bag.seat_log import read_seat_motion
from seat_occupant_sim.model import model_from_options
log, out = sys.argv[1], (Path(sys.argv[2]) if sys.argv[2] != '-' else None)
started = time.perf_counter()
samples = sum(len(t) for t, _ in read_seat_motion(log))
read_s = time.perf_counter() - started
params, integration = model_from_options({})
from seat_occupant_sim.model import Simulator
advance, in_model = Simulator.advance, [0.0, 0.0]
def timed_advance(self, *args, **kwargs):   # the model's share of this very run
    wall, cpu = time.perf_counter(), time.thread_time()
    try:
        return advance(self, *args, **kwargs)
    finally:
        in_model[0] += time.perf_counter() - wall
        in_model[1] += time.thread_time() - cpu
Simulator.advance = timed_advance
def waits():                  # this thread's time runnable but off a CPU (s), if Linux says
    try:
        with open(f'/proc/self/task/{threading.get_native_id()}/schedstat') as f:
            return int(f.read().split()[1]) * 1e-9
    except OSError:
        return float('nan')
main_wall, main_cpu, waited = time.perf_counter(), time.thread_time(), waits()
summary = run_replay(log, params, integration, options=ReplayOptions(out=out, overwrite=True))
main_wall, main_cpu = time.perf_counter() - main_wall, time.thread_time() - main_cpu
waited = waits() - waited
Simulator.advance = advance
driver_s = None
if out is None:                    # the offline driver alone, on the samples held in memory
    import numpy as np
    from seat_occupant_sim.model import Simulator
    from seat_occupant_sim.offline.driver import simulate_samples
    blocks = list(read_seat_motion(log))
    sim = Simulator(params, integration)
    sim.set_seat_frequency(None)
    started = time.perf_counter()
    for _ in simulate_samples(sim, blocks):
        pass
    driver_s = time.perf_counter() - started
print(json.dumps({'read_s': read_s, 'driver_s': driver_s, 'samples': samples,
                  'model_in_run_s': in_model[0], 'model_in_run_cpu_s': in_model[1],
                  'main_cpu_s': main_cpu, 'main_waited_s': waited,
                  'main_wall_s': main_wall, **summary.to_dict()}))
'''


def replay(log: Path, out: Path | None) -> dict:
    """One replay in a fresh process: its JSON summary plus the peak RSS."""
    process = subprocess.Popen([sys.executable, '-c', REPLAY_SCRIPT, str(log),
                                str(out) if out else '-'], cwd=REPO, stdout=subprocess.PIPE,
                               text=True)
    output = process.stdout.read()
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode:
        raise SystemExit(f'replay failed ({process.returncode})')
    result = json.loads(output)
    result['peak_rss_mib'] = usage.ru_maxrss / 1024
    return result


def substep_us() -> float:
    """This machine's model cost now: best of 3 of 100 000 RK4 substeps in one call, the
    replay's kernel (the figure bench_model prints)."""
    from seat_occupant_sim.model import model_from_options, Simulator
    sim = Simulator(*model_from_options({}))
    seat = np.sin(np.arange(200_001) * 1e-3)
    times = []
    for _ in range(4):
        started = time.perf_counter()
        sim.advance(seat)
        times.append(time.perf_counter() - started)
    return min(times[1:]) / 100_000 * 1e6


def report_replay(label: str, r: dict) -> None:
    model_s = r['log_duration_s'] * 1e4 * MODEL_US[0] * 1e-6        # dt = 1e-4 s
    print(f'  {label}: {r["log_duration_s"]:.0f} s of log, {r["samples"]} samples in '
          f'{r["wall_s"]:.2f} s = {r["times_real_time"]:.0f}x real time '
          f'({r["times_real_time_after_startup"]:.0f}x after the {r["startup_s"]:.2f} s '
          f'model start-up); peak RSS {r["peak_rss_mib"]:.0f} MiB; reading alone '
          f'{r["read_s"]:.2f} s ({r["samples"] / r["read_s"] / 1e6:.2f} M samples/s)'
          + (f'; wrote {r["messages_written"]} messages' if r['out'] else '')
          + (f'; offline driver + model alone {r["driver_s"]:.2f} s' if r['driver_s'] else '')
          + f'; the model kernel alone would take {model_s:.2f} s '
          f'({r["log_duration_s"] / model_s:.0f}x real time): the replay costs '
          f'{r["wall_s"] / model_s:.2f}x the model; ' + _in_run(r))


def _in_run(r: dict) -> str:
    """The replay over the model's own time in it (the CPU clock may tick too coarsely for a
    tiny log)."""
    if not (r['model_in_run_s'] > 0 and r['model_in_run_cpu_s'] > 0):
        return 'in-run: the model took too little time in this replay to compare with'
    return ('in-run (the model\'s time inside this replay, robust to the load changing '
            f'between runs): wall {r["wall_s"] / r["model_in_run_s"]:.2f}x, main-thread CPU '
            f'{r["main_cpu_s"] / r["model_in_run_cpu_s"]:.2f}x the model (in it: '
            f'{r["model_in_run_cpu_s"]:.2f} s of CPU, {r["model_in_run_s"]:.2f} s of wall); the '
            f'main thread waited {r["main_waited_s"]:.2f} s for a CPU (runnable, its core taken) '
            f'and slept {r["main_wall_s"] - r["main_cpu_s"] - r["main_waited_s"]:.2f} s '
            '(queues, GIL)')


def bench_replay(minutes: float, directory: Path) -> None:
    print(f'offline replay of a {minutes:g}-minute 1 kHz Imu log')
    logs = {}
    for name, seconds in (('short', minutes * 6.0), ('long', minutes * 60.0)):
        path = directory / f'{name}.mcap'
        started = time.perf_counter()
        count = make_log(path, seconds)
        logs[name] = path
        print(f'  generated {name} log: {count} messages, {path.stat().st_size / 2**20:.1f} '
              f'MiB in {time.perf_counter() - started:.1f} s')
    short = replay(logs['short'], None)
    long = replay(logs['long'], None)
    report_replay('summary only, short log', short)
    report_replay('summary only, long log ', long)
    long_out = replay(logs['long'], directory / 'out.mcap')
    report_replay('with --out, long log   ', long_out)
    ratio = long['peak_rss_mib'] / short['peak_rss_mib']
    print(f'  peak RSS long/short (10x the log): {ratio:.2f} (1.0 = flat in log length)')


def bench_drive(minutes: float, directory: Path) -> None:
    print(f'summary of a {minutes:g}-minute drive log with a 100 Hz Imu (comfort included)')
    runs = {}
    for name, seconds in (('short', minutes * 6.0), ('long', minutes * 60.0)):
        path = directory / f'drive_{name}.mcap'
        make_log(path, seconds, rate_hz=100.0)
        runs[name] = replay(path, None)
        report_replay(f'{name} drive log', runs[name])
    ratio = runs['long']['peak_rss_mib'] / runs['short']['peak_rss_mib']
    print(f'  peak RSS long/short (10x the log): {ratio:.2f} (1.0 = flat in log length)')


def bench_recording(seconds: float, directory: Path) -> None:
    import rclpy
    from sensor_msgs.msg import Imu
    from seat_occupant_sim.ros.recorder import recorder_command
    try:
        from seat_occupant_msgs.msg import OccupantState
        state_type = 'seat_occupant_msgs/msg/OccupantState'
    except ImportError:
        OccupantState, state_type = Imu, 'sensor_msgs/msg/Imu'
    print(f'recording at 1 kHz for {seconds:g} s (Imu + {state_type.split("/")[-1]})')
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(DOMAIN))
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(REPO), env.get('PYTHONPATH')]))
    path = directory / 'recorded.mcap'
    recorder = subprocess.Popen(
        recorder_command(path, [('seat/imu', 'sensor_msgs/msg/Imu'), ('occupant/state',
                                                                      state_type)],
                         exit_with_parent=False, overwrite=True),
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    node = rclpy.create_node('bench_publisher', context=context)
    publishers = [node.create_publisher(Imu, 'seat/imu', 10),
                  node.create_publisher(OccupantState, 'occupant/state', 10)]
    messages = [Imu(), OccupantState()]
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not all(p.get_subscription_count()
                                                   for p in publishers):
        time.sleep(0.05)
    time.sleep(0.5)
    cpu_before, wall_before = _cpu_seconds(recorder.pid), time.monotonic()
    count, late = int(seconds * 1000), 0
    start = time.monotonic()
    for k in range(count):
        for publisher, message in zip(publishers, messages):
            publisher.publish(message)
        delay = start + (k + 1) / 1000.0 - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            late += 1
    cpu = (_cpu_seconds(recorder.pid) - cpu_before) / (time.monotonic() - wall_before)
    time.sleep(1.0)
    recorder.send_signal(signal.SIGINT)
    output = recorder.communicate(timeout=60)[0]
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    final = [line for line in output.splitlines() if 'received' in line]
    print(f'  published {count} messages on each of 2 topics ({late} publish periods late); '
          f'recorder CPU {100 * cpu:.1f} % of a core while recording')
    print(f'  recorder: {final[-1].split("]: ")[-1] if final else output[-500:]}')
    print(f'  file: {path.stat().st_size / 2**20:.1f} MiB')


def _cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--minutes', type=float, default=10.0, help='long log length')
    parser.add_argument('--drive-minutes', type=float, default=60.0,
                        help='100 Hz drive log length')
    parser.add_argument('--record-seconds', type=float, default=60.0)
    parser.add_argument('--skip-record', action='store_true')
    parser.add_argument('--skip-replay', action='store_true')
    parser.add_argument('--skip-drive', action='store_true')
    args = parser.parse_args()
    MODEL_US[0] = substep_us()
    print(f'model kernel now: {MODEL_US[0]:.3f} us a substep (the replay steps 10 000 a second '
          'of log)')
    with tempfile.TemporaryDirectory(prefix='bench_replay_') as directory:
        if not args.skip_replay:
            bench_replay(args.minutes, Path(directory))
        if not args.skip_drive:
            bench_drive(args.drive_minutes, Path(directory))
        if not args.skip_record:
            bench_recording(args.record_seconds, Path(directory))


if __name__ == '__main__':
    main()
