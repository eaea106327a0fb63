"""Shared fixtures: the repository's paths and the real `locomech` binary."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "examples" / "robots"


def _binary():
    """The `locomech` binary: $LOCOMECH_BIN, else built by cargo (debug profile)."""
    given = os.environ.get("LOCOMECH_BIN")
    if given:
        path = Path(given)
        if not path.is_file():
            pytest.fail(f"LOCOMECH_BIN={given} is not a file")
        return path
    # the build fails loudly (check=True) rather than skipping the comparisons
    subprocess.run(["cargo", "build", "-q", "-p", "locomech-cli"], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "debug" / "locomech"


@pytest.fixture(scope="session")
def cli():
    """Runs `locomech ARGS --format json` and returns the parsed JSON (fails on a non-zero exit)."""
    binary = _binary()

    def run(*args, fmt="json"):
        cmd = [str(binary), *map(str, args)]
        if fmt:
            cmd += ["--format", fmt]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise AssertionError(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr}")
        return json.loads(r.stdout)

    return run


@pytest.fixture(scope="session")
def cli_error():
    """Runs `locomech ARGS`, expecting failure; returns its stderr."""
    binary = _binary()

    def run(*args):
        r = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        assert r.returncode != 0, f"locomech {' '.join(map(str, args))} succeeded"
        return r.stderr

    return run
