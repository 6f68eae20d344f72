"""What the Python tests share: the command line they compare with (HYDROSERVO_CLI,
set by scripts/test-python.sh; else target/debug/hydroservo-cli from the root), run
with --json and read."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli_path() -> str:
    path = os.environ.get("HYDROSERVO_CLI") or str(ROOT / "target" / "debug" / "hydroservo-cli")
    if not os.path.exists(path):
        pytest.fail(f"the command line {path} is not built: run `cargo build -p hydroservo-cli` (scripts/test-python.sh does)")
    return path


def cli(*args: str) -> str:
    """The command line's stdout for ``args``; a failure fails the test."""
    done = subprocess.run([cli_path(), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def cli_json(*args: str):
    return json.loads(cli(*args))
