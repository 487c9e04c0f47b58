"""Shared fixtures of the Python module's tests: the demla program of the same build (the
command line the module must agree with) and the project's data folder."""
import json
import os
import subprocess
from pathlib import Path

import pytest

import demla

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def exe():
    return demla.executable()


@pytest.fixture(scope="session")
def cli(exe):
    """cli(*args) -> the JSON the command line prints with --json (exit status checked)."""

    def run(*args):
        p = subprocess.run([exe, *args], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)

    return run


@pytest.fixture(scope="session")
def cli_error(exe):
    """cli_error(*args) -> (exit status, the error line without "demla: error: ")."""

    def run(*args):
        p = subprocess.run([exe, *args], capture_output=True, text=True)
        line = p.stderr.strip().splitlines()[-1]
        return p.returncode, line.removeprefix("demla: error: ")

    return run


@pytest.fixture(scope="session")
def data():
    return ROOT / "data"
