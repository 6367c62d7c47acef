# Fixtures and helpers of the tests of stemdem's Python API (issue 13, docs/python.md).
# The truth of these tests is the CLI: a run in process must give the numbers of
# `stemdem run SCENARIO --out DIR` bit for bit. The CSV files are read with Python's float(), which
# is exact on the shortest round-trip text the CLI writes, so `==` (never approx) is the comparison.
#
# Environment (set by the ctest entries):
#   STEMDEM_BINARY      the CLI (build/release/stemdem)
#   STEMDEM_SOURCE_DIR  the source tree (for examples/)
#   PYTHONPATH          build/release/python, where the package `stemdem` is built

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent

# summary.json keys that measure the machine, not the run: they differ between any two runs
# (docs/python.md names wall_time and node_steps_per_second; a settled scenario also times its
# settling).
WALL_KEYS = ("wall_time", "node_steps_per_second", "settling.wall_time")


def _binary():
    b = os.environ.get("STEMDEM_BINARY")
    if b:
        return b
    return str(HERE.parents[1] / "build" / "release" / "stemdem")


def _source_dir():
    s = os.environ.get("STEMDEM_SOURCE_DIR")
    return Path(s) if s else HERE.parents[1]


def cli(*args, check=True, timeout=600, cwd=None):
    """Runs the CLI with the arguments; returns the CompletedProcess (text)."""
    p = subprocess.run([_binary(), *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, cwd=cwd)
    if check and p.returncode != 0:
        raise AssertionError(f"stemdem {' '.join(map(str, args))} failed ({p.returncode}):\n"
                             f"{p.stdout}\n{p.stderr}")
    return p


def run_cli(scenario, out):
    """`stemdem run SCENARIO --out OUT -q`; returns OUT as a Path."""
    cli("run", scenario, "--out", out, "-q")
    return Path(out)


def _cell(text):
    return float(text) if text != "" else float("nan")


def read_csv_with_units(path):
    """Reads a CSV of stemdem (header `name [unit]`): returns (columns, units), columns a dict
    name -> numpy array in file order: float64 when every cell is a number (empty cells NaN),
    str otherwise."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns, units = {}, {}
    for k, cell in enumerate(header):
        name, unit = cell, ""
        if cell.endswith("]") and " [" in cell:
            name, unit = cell[:-1].split(" [", 1)
        assert name not in columns, f"{path}: duplicate column {name}"
        texts = [r[k] for r in body]
        try:
            columns[name] = np.array([_cell(t) for t in texts], dtype=np.float64)
        except ValueError:
            columns[name] = np.array(texts, dtype=str)
        units[name] = unit
    return columns, units


def read_csv(path):
    """dict name (without ' [unit]') -> numpy array, see read_csv_with_units."""
    return read_csv_with_units(path)[0]


def load_json(path):
    with open(path) as f:
        return json.load(f)


def without(d, keys):
    """A copy of the dict d without the keys (dotted paths such as 'inputs.scenario_file' too)."""
    out = json.loads(json.dumps(d))  # deep copy, same numbers (json round trip is exact)
    for key in keys:
        parts = key.split(".")
        t = out
        for p in parts[:-1]:
            t = t.get(p, {}) if isinstance(t, dict) else {}
        if isinstance(t, dict):
            t.pop(parts[-1], None)
    return out


def same_array(a, b):
    """Equal element by element with ==, shapes equal; NaN equals NaN (empty cells)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        return bool(np.array_equal(a.astype(np.float64), b.astype(np.float64), equal_nan=True))
    return bool(np.array_equal(a, b))


def assert_columns_equal(expected, got, what):
    """Every column of `expected` (from a CSV) equals got[name], and got has the same names."""
    assert list(got.keys()) == list(expected.keys()), f"{what}: column names differ"
    for name, column in expected.items():
        g = np.asarray(got[name])
        assert g.shape == column.shape, f"{what}[{name}]: shape {g.shape} != {column.shape}"
        if not same_array(column, g):
            bad = np.flatnonzero(~((column == g) | (column != column)))
            i = int(bad[0]) if bad.size else 0
            raise AssertionError(f"{what}[{name}] differs at row {i}: file {column[i]!r}, "
                                 f"API {g[i]!r} ({bad.size} rows differ)")


@pytest.fixture(scope="session")
def stemdem_binary():
    b = _binary()
    assert Path(b).is_file(), f"STEMDEM_BINARY {b} is not a file"
    return b


@pytest.fixture(scope="session")
def source_dir():
    return _source_dir()


@pytest.fixture(scope="session")
def examples(source_dir):
    return source_dir / "examples"


@pytest.fixture(scope="session")
def stemdem():
    import stemdem as module
    return module
