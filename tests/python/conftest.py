import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args, cwd=None, timeout=600):
    """Run the installed CLI in a subprocess, as a user would; returns CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "servotraj", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture
def repo():
    return REPO
