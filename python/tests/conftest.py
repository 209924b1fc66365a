"""Shared helpers: the repository's test files and the `clpt` CLI the package is compared with."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
OCEAN = ROOT / "crates" / "clpt_ocean" / "tests" / "data"
GLIDER = ROOT / "crates" / "clpt_glider" / "tests" / "data"


def cli_path():
    """The `clpt` binary: $CLPT_BIN, else the workspace's debug or release build."""
    env = os.environ.get("CLPT_BIN")
    if env:
        return env
    for p in (ROOT / "target" / "debug" / "clpt", ROOT / "target" / "release" / "clpt"):
        if p.exists():
            return str(p)
    found = shutil.which("clpt")
    if found:
        return found
    pytest.fail("no clpt binary: build it (cargo build -p clpt_cli) or set CLPT_BIN")


def clpt_cli(*args, stdin=None):
    """Runs the CLI; returns its standard output (fails the test on a non-zero exit)."""
    r = subprocess.run([cli_path(), *map(str, args)], input=stdin, capture_output=True, text=True)
    assert r.returncode == 0, f"clpt {' '.join(map(str, args))} failed: {r.stderr}"
    return r.stdout


def clpt_json(*args, stdin=None):
    return json.loads(clpt_cli(*args, stdin=stdin))


def clpt_fails(*args, stdin=None):
    """Runs the CLI expecting a refusal; returns its one-line message."""
    r = subprocess.run([cli_path(), *map(str, args)], input=stdin, capture_output=True, text=True)
    assert r.returncode != 0, f"clpt {' '.join(map(str, args))} should have failed"
    return r.stderr.strip()


def close(a, b, rel=1e-9, abs_=0.0):
    """Element-wise |a − b| ≤ abs + rel·|b|, NaN equal to NaN."""
    import numpy as np

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    assert (nan_a == nan_b).all(), "NaN in different places"
    ok = np.abs(a[~nan_a] - b[~nan_b]) <= abs_ + rel * np.abs(b[~nan_b])
    assert ok.all(), f"{(~ok).sum()} values differ; largest {np.max(np.abs(a[~nan_a] - b[~nan_b]))}"
    return True
