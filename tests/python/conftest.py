"""Shared fixtures of the roughscan Python tests (run by ctest as python_pytest with
PYTHONPATH=build/python and ROUGHSCAN_EXE=build/app/roughscan, from the repository root)."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
# A small quickstart (0.8 m x 0.5 m of ground) so a world builds in a fraction of a second.
SMALL = {"terrain.size_m": "[0.8, 0.5]"}


@pytest.fixture(scope="session")
def exe():
    path = os.environ.get("ROUGHSCAN_EXE", str(ROOT / "build" / "app" / "roughscan"))
    if not os.path.exists(path):
        pytest.fail(f"ROUGHSCAN_EXE {path} does not exist (build the roughscan target)")
    return path


@pytest.fixture(scope="session")
def root():
    return ROOT


def cli(exe, *args, cwd=ROOT):
    """Runs the roughscan CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([exe, *map(str, args)], cwd=cwd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr
