"""Run a seat-occupant sub-command in this process and capture what it prints."""

import argparse
import subprocess
import sys

from seat_occupant_sim.cli import comfort_command, predict_command


def _run(name: str, module, argv: list[str], capsys) -> tuple[int, str, str]:
    """``seat-occupant NAME ARGV`` of the sub-command ``module``: (exit, stdout, stderr)."""
    parser = argparse.ArgumentParser(prog='seat-occupant')
    module.register(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args([name, *argv])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def child_argv(*args: str) -> list[str]:
    """argv of ``seat-occupant ARGS`` in a child process (this interpreter, the CLI's main)."""
    code = 'import sys; from seat_occupant_sim.cli import main; sys.exit(main())'
    return [sys.executable, '-c', code, *args]


def play_live(log, domain: int, timeout: float, speed: float = 1.0,
              subscribers: int = 1) -> subprocess.CompletedProcess:
    """``seat-occupant replay LOG --live --clock 200 --speed SPEED --delay 2.5 --subscribers N``
    in a child process on ROS domain ``domain``: the player of the live parity tests (N = 2
    for a node that records its input: the node and its recorder)."""
    from test_bag_fixtures import REPO, ros_env
    return subprocess.run(child_argv('replay', str(log), '--live', '--clock', '200', '--speed',
                                     str(speed), '--delay', '2.5', '--subscribers',
                                     str(subscribers)), cwd=REPO, env=ros_env(domain),
                          capture_output=True, text=True, timeout=timeout)


def run_comfort(argv: list[str], capsys) -> tuple[int, str, str]:
    """``seat-occupant comfort ARGV``: (exit code, stdout, stderr)."""
    return _run('comfort', comfort_command, argv, capsys)


def run_predict(argv: list[str], capsys) -> tuple[int, str, str]:
    """``seat-occupant predict ARGV``: (exit code, stdout, stderr)."""
    return _run('predict', predict_command, argv, capsys)
