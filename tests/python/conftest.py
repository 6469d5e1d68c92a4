"""What the Python tests share: the command line binary, the source tree, a fresh folder per test."""

import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("COOPMANIP_BIN", str(SOURCE / "build" / "bin" / "coopmanip"))


def coopmanip(*args, check=True):
    """Runs the command line; returns the CompletedProcess."""
    r = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"coopmanip {' '.join(map(str, args))}: exit {r.returncode}: {r.stdout}{r.stderr}")
    return r


@pytest.fixture
def source():
    return SOURCE
