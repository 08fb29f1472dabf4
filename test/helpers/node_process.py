"""Run the installed occupant_node executable (what `ros2 run` starts) in its own process."""

import signal
import subprocess
import time
from pathlib import Path

from helpers.processes import REPO, ros_env

EXECUTABLE = REPO / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
DEFAULT_PARAMS = REPO / 'config' / 'occupant.yaml'


class NodeProcess:
    """occupant_node with a params file and ``-p name:=value`` overrides; output to a log.

    ``env``: extra environment variables for the node process. ``remap``: ROS remapping
    rules such as ``__ns:=/driver`` (one ``-r`` each); ``log_name`` tells the logs of
    several nodes in one directory apart.
    """

    def __init__(self, log_dir: Path, params_file: Path | None = DEFAULT_PARAMS,
                 env: dict[str, str] | None = None, remap: tuple[str, ...] = (),
                 log_name: str = 'occupant_node', **overrides) -> None:
        args = [str(EXECUTABLE), '--ros-args']
        for rule in remap:
            args += ['-r', rule]
        if params_file is not None:
            args += ['--params-file', str(params_file)]
        for name, value in overrides.items():
            args += ['-p', f'{name.replace("__", ".")}:={format_value(value)}']
        self.log_path = log_dir / f'{log_name}.log'
        self.log = open(self.log_path, 'w')
        self.process = subprocess.Popen(args, cwd=REPO, env=ros_env(**(env or {})),
                                        stdout=self.log, stderr=subprocess.STDOUT)

    def output(self) -> str:
        """Everything the node printed so far."""
        if not self.log.closed:
            self.log.flush()
        return self.log_path.read_text()

    def alive(self) -> bool:
        """True while the process runs."""
        return self.process.poll() is None

    def stop(self, sig: int = signal.SIGINT, timeout: float = 20.0) -> int:
        """Send ``sig`` and wait; returns the exit status."""
        if self.alive():
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()
        return self.process.returncode

    def __enter__(self) -> 'NodeProcess':
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def format_value(value) -> str:
    """A Python value as ROS command-line parameter text."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(format_value(v) for v in value) + ']'
    return str(value)


def wait_until(predicate, timeout: float) -> bool:
    """Poll ``predicate`` every 50 ms; True when it held before ``timeout``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False
