"""A real headless browser (Debian's chromium) that loads a page and reports what it saw.

Console output is read from chromium's own log (--enable-logging=stderr: one INFO:CONSOLE line
per console message or uncaught error); the DOM after load from --dump-dom; pixels from
--screenshot, in the same run. Each run has a fresh profile, and the browser's own network
services are off.
"""

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--enable-logging=stderr', '--v=0']
CONSOLE = re.compile(r'INFO:CONSOLE[^\]]*\] (.*)')


def chromium() -> str:
    """The browser's path; AssertionError saying how to get it (tools/ensure_chromium.sh)."""
    path = shutil.which('chromium') or shutil.which('chromium-browser')
    assert path, 'chromium is not installed: run tools/ensure_chromium.sh (make setup does)'
    return path


@dataclass
class PageLoad:
    dom: str
    console: list[str]
    screenshot: Path


def load(page: Path, work: Path, width: int = 1300, height: int = 3000) -> PageLoad:
    """Open ``page`` once with a fresh profile: DOM after load, console, screenshot."""
    shot = work / 'screenshot.png'
    result = subprocess.run(
        [chromium(), *FLAGS, f'--user-data-dir={work / "profile"}', f'--screenshot={shot}',
         f'--window-size={width},{height}', '--dump-dom', page.resolve().as_uri()],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    console = [m.group(1) for m in CONSOLE.finditer(result.stderr)]
    return PageLoad(result.stdout, console, shot)
