"""Start Python programs in their own process with the test environment."""

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def ros_env(**extra: str) -> dict[str, str]:
    """The current environment (loopback DDS, this run's domain) plus ``extra``."""
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env['PYTHONPATH'] = os.pathsep.join(
        filter(None, [str(REPO / 'test'), str(REPO), env.get('PYTHONPATH', '')]))
    env.update(extra)
    return env


def start_python(args: list[str], **popen) -> subprocess.Popen:
    """Run ``python ARGS`` from the repo root; stdout and stderr are captured together."""
    return subprocess.Popen(
        [sys.executable, *args], cwd=REPO, env=popen.pop('env', ros_env()),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen)


def run_with_file_size_limit(script: str, path: Path, limit: int) -> subprocess.CompletedProcess:
    """``python -c script path`` with files limited to ``limit`` bytes: writes past it fail
    with EFBIG (SIGXFSZ ignored), a full disk that needs no mount."""
    def limit_file_size():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return subprocess.run([sys.executable, '-c', script, str(path)], capture_output=True,
                          text=True, timeout=60, preexec_fn=limit_file_size)
