"""Start Python programs in their own process with the test environment."""

import os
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
