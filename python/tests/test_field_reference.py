"""The field case's independent reference (crates/clpt_engine/tests/data/field_seed_1):
the committed reference.json is what its numpy script computes from the committed
inputs.json (the engine's test compares the engine with it)."""

import json
import math
import shutil
import subprocess
import sys

from conftest import ROOT

DATA = ROOT / "crates" / "clpt_engine" / "tests" / "data" / "field_seed_1"


def numbers(value, path=""):
    """Every number in a JSON value, by its path."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from numbers(v, f"{path}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from numbers(v, f"{path}[{i}]")
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path, value


def test_the_committed_reference_is_the_scripts_output(tmp_path):
    shutil.copy(DATA / "inputs.json", tmp_path / "inputs.json")
    subprocess.run([sys.executable, str(DATA / "reference.py"), str(tmp_path)], check=True, capture_output=True)
    ours = json.loads((tmp_path / "reference.json").read_text())
    committed = json.loads((DATA / "reference.json").read_text())
    ours.pop("numpy")
    committed.pop("numpy")
    a, b = dict(numbers(ours)), dict(numbers(committed))
    assert a.keys() == b.keys()
    for path, value in a.items():
        # Another numpy's least squares may round differently in the last digits.
        assert math.isclose(value, b[path], rel_tol=1e-9, abs_tol=1e-9), (path, value, b[path])
    assert len(a) == 1 + 2 + 4 * 8 * 2 + 5  # the seed, the mean, 4 series of 8 fixes (east, north), 5 RMS
