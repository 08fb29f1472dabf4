"""Generated documentation matches the code it documents."""

import subprocess
import sys

from helpers.processes import REPO


def test_parameter_page_is_current():
    result = subprocess.run([sys.executable, 'tools/gen_parameter_docs.py', '--check'], cwd=REPO)
    assert result.returncode == 0, 'docs/parameters.md is stale: run tools/gen_parameter_docs.py'
