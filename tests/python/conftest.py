"""Shared by the Python tests (ctest python_bindings runs `python3 -m pytest tests/python` with
build/python on PYTHONPATH and SHOAL_CLI naming the built `shoal` tool)."""
import json
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    """Runs the `shoal` tool: cli(args..., out=folder) -> CompletedProcess (text)."""
    tool = os.environ.get("SHOAL_CLI")
    if not tool:
        pytest.skip("SHOAL_CLI is not set (ctest sets it to the built tool)")

    def run(*args, check=True):
        done = subprocess.run([tool, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode not in (0,):
            raise AssertionError("shoal " + " ".join(map(str, args)) + " exited " + str(done.returncode) + ":\n" +
                                 done.stdout + done.stderr)
        return done
    return run


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)
