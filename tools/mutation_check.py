"""Mutation check: break one core rule at a time and show that the tests notice.

Each mutation replaces one exact piece of product code (it must occur exactly once), runs the
tests that cover that rule, and restores the file byte for byte, whatever happens (an error, a
Ctrl-C, SIGTERM). A mutation that no test fails on is a gap in the suite: the exit status is 1
then. A mutation whose code is not in this checkout (a rule another branch adds) is reported
as absent, not counted. Files must be unmodified in git before a mutation touches them.

    tools/ros_env.sh python tools/mutation_check.py [--list] [NAME ...]
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str
    original: str
    mutated: str
    tests: tuple[str, ...]


MODEL_TESTS = ('test/test_model_reference.py', 'test/test_model_experiment.py',
               'test/test_model_dynamics.py')
MUTATIONS = (
    Mutation('friction sign flipped',
             'seat_occupant_sim/model/equations.py',
             '(slip / v_eps)\n                else:\n                    f_back = force if slip > 0.0 '
             'else (-force if slip < 0.0 else 0.0)\n                w[dst, back, c] += f_back\n',
             '(slip / v_eps)\n                else:\n                    f_back = force if slip > 0.0 '
             'else (-force if slip < 0.0 else 0.0)\n                w[dst, back, c] -= f_back\n',
             MODEL_TESTS),
    Mutation("kernel: the seat under the pelvis ignored (the body's steps for every model)",
             'seat_occupant_sim/model/kernels.py',
             '    if has_seat(q):\n        return _seat_steps(',
             '    if False:\n        return _seat_steps(',
             ('test/test_seat_mounting.py',)),
    Mutation('Wk a-v transition pole f4 moved 5 % (12.5 -> 13.125 Hz)',
             'seat_occupant_sim/comfort/weightings.py',
             "0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),",
             "0.4, 100.0, 12.5, 13.125, 0.63, 2.37, 0.91, 3.35, 0.91),",
             ('test/test_comfort_weightings.py', 'test/test_comfort_metrics.py')),
    Mutation('Wd high-pass pole f1 moved 5 % (0.4 -> 0.42 Hz)',
             'seat_occupant_sim/comfort/weightings.py',
             "0.4, 100.0, 2.0, 2.0, 0.63),",
             "0.42, 100.0, 2.0, 2.0, 0.63),",
             ('test/test_comfort_weightings.py', 'test/test_comfort_metrics.py')),
    Mutation('gravity off by 1 % (seat input: 9.80665 -> 9.9047 m/s^2)',
             'seat_occupant_sim/contract.py',
             'GRAVITY_M_S2 = 9.80665 ',
             'GRAVITY_M_S2 = 9.9047 ',
             ('test/test_seat_frame.py', 'test/test_seat_motion_offline.py',
              'test/test_seat_motion_stream.py', 'test/test_bag_replay.py')),
    Mutation("gravity off by 1 % (the paper's experiment: G g at the seat, contract's g)",
             'seat_occupant_sim/contract.py',
             'GRAVITY_M_S2 = 9.80665 ',
             'GRAVITY_M_S2 = 9.9047 ',
             ('test/test_model_experiment.py', 'test/test_model_cli.py')),
    Mutation('lateral axis: cross product reversed (up x fore -> fore x up)',
             'seat_occupant_sim/seat_motion/seat_frame.py',
             'np.vstack((fore, np.cross(self.up, fore), self.up))',
             'np.vstack((fore, np.cross(fore, self.up), self.up))',
             ('test/test_seat_frame.py', 'test/test_seat_axes_comfort.py')),
    Mutation('lever arm: cross product reversed (alpha x r -> r x alpha)',
             'seat_occupant_sim/seat_motion/seat_position.py',
             'return _cross(a, self.r[None, :])',
             'return _cross(self.r[None, :], a)',
             ('test/test_seat_position.py',)),
    Mutation("grid walk: an interval's slope kept past the interval",
             'seat_occupant_sim/seat_motion/stream_kernels.py',
             '                j += 1\n            slope = (a[j + 1] - a[j]) / (t[j + 1] - t[j])\n',
             '                j += 1\n',
             ('test/test_seat_motion_stream.py',)),
    Mutation("replay: OUT's thread stopped only when the replay ends well (Ctrl-C loses batches)",
             'seat_occupant_sim/offline/replay.py',
             '                self.metering.close()\n            if self.writing is not None:\n'
             '                self.writing.stop()\n        if self.writing is not None:\n',
             '                self.metering.close()\n        if self.writing is not None:\n'
             '            self.writing.stop()\n',
             ('test/test_bag_replay.py',)),
    Mutation("seat grid: the seat integrator not restarted at a new segment",
             'seat_occupant_sim/offline/seat_grid.py',
             '        if self._integrator is not None:\n            self._integrator.reset()\n',
             '',
             ('test/test_seat_grid.py',)),
    Mutation("seat grid: samples dropped from the streams two steps too early",
             'seat_occupant_sim/offline/seat_grid.py',
             'stream.drop_before(last * dt)',
             'stream.drop_before((last + 2) * dt)',
             ('test/test_seat_grid.py',)),
    Mutation("recording: the node's state history left at state_qos_depth (10)",
             'seat_occupant_sim/ros/occupant_node.py',
             '            return recorded_depth(depth, MAX_PUBLISH_RATE_HZ)\n',
             '            return depth\n',
             ('test/test_bag_node_recording.py',)),
    Mutation('wake-ups: ticks merged across a change of seat frequency',
             'seat_occupant_sim/ros/occupant_node.py',
             '        if self.source is None or not self.started:\n            return True\n',
             '        return True\n',
             ('test/test_node_wake_rate.py',)),
)


class Interrupted(Exception):
    pass


def _raise_interrupted(signum, frame):
    raise Interrupted(f'signal {signum}')


def clean_in_git(path: Path) -> bool:
    done = subprocess.run(['git', 'status', '--porcelain', '--', str(path)], cwd=REPO,
                          capture_output=True, text=True, check=True)
    return done.stdout.strip() == ''


def run_tests(tests: tuple[str, ...]) -> tuple[int, list[str], str]:
    """(pytest's exit status, the failed test ids, its output's tail)."""
    done = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-x', '-p', 'no:cacheprovider',
                           '-rf', *tests], cwd=REPO, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONDONTWRITEBYTECODE='1'))
    failed = [line.split()[1] for line in done.stdout.splitlines()
              if line.startswith('FAILED ')]
    return done.returncode, failed, done.stdout[-1500:]


def check(mutation: Mutation) -> str:
    """'killed', 'SURVIVED', 'absent' or 'error', with the reason printed."""
    path = REPO / mutation.path
    if not path.exists() or path.read_text().count(mutation.original) == 0:
        print(f'  absent: {mutation.path} has no {mutation.original!r} in this checkout')
        return 'absent'
    original = path.read_bytes()
    text = original.decode()
    if text.count(mutation.original) != 1:
        print(f'  error: {mutation.original!r} occurs {text.count(mutation.original)} times')
        return 'error'
    if not clean_in_git(path):
        print(f'  error: {mutation.path} has uncommitted changes; not touching it')
        return 'error'
    try:
        path.write_text(text.replace(mutation.original, mutation.mutated))
        status, failed, tail = run_tests(mutation.tests)
    finally:
        path.write_bytes(original)
    assert path.read_bytes() == original, f'{path} not restored'
    if status == 1 and failed:
        print(f'  killed by {failed[0]}')
        return 'killed'
    if status == 0:
        print(f'  SURVIVED: {", ".join(mutation.tests)} all pass with it')
        return 'SURVIVED'
    print(f'  error: pytest exit status {status} (not a test failure)\n{tail}')
    return 'error'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('names', nargs='*', help='substrings of mutation names (default: all)')
    parser.add_argument('--list', action='store_true', help='list the mutations and stop')
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS
              if not args.names or any(n.lower() in m.name.lower() for n in args.names)]
    if args.list:
        for mutation in chosen:
            print(f'{mutation.name}: {mutation.path}; {" ".join(mutation.tests)}')
        return 0
    signal.signal(signal.SIGTERM, _raise_interrupted)
    outcomes = {}
    for mutation in chosen:
        print(f'{mutation.name} ({mutation.path})', flush=True)
        outcomes[mutation.name] = check(mutation)
    print('\nsummary:')
    for name, outcome in outcomes.items():
        print(f'  {outcome:8s} {name}')
    return 1 if any(o in ('SURVIVED', 'error') for o in outcomes.values()) else 0


if __name__ == '__main__':
    sys.exit(main())
