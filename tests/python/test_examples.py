# Every example scenario run in process by stemdem.run() gives the CLI's outputs bit for bit
# (docs/python.md: "Everything below calls the same C++ library as the CLI"; Result: "the same numbers,
# bit for bit, as the CLI's summary.json"). The truth is the CLI's files of the same scenario file;
# the comparison is == on the numbers Python's float() reads from the shortest round-trip text.
# The CLI runs in a subprocess while the same scenario runs in process, so the two take the time
# of one on two cores.

import subprocess
from pathlib import Path

import numpy as np
import pytest

import conftest
from conftest import (WALL_KEYS, assert_columns_equal, load_json, read_csv, read_csv_with_units,
                      run_cli, same_array, without)


def _example_files():
    ex = conftest._source_dir() / "examples"
    files = sorted(ex.glob("*.toml")) + sorted((ex / "rockfall").glob("*.toml"))
    assert files, f"no example scenario under {ex}"
    return files


EXAMPLES = _example_files()


def _start_cli(scenario, out):
    return subprocess.Popen([conftest._binary(), "run", str(scenario), "--out", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait(p, timeout=900):
    out, err = p.communicate(timeout=timeout)
    assert p.returncode == 0, f"stemdem run failed ({p.returncode}): {out}\n{err}"


# trajectory.csv's columns (one row per rock and output time, `body` names the rock) -> the
# arrays of r.trajectories[rock].
_VECTORS = {"position": ("x", "y", "z"), "velocity": ("vx", "vy", "vz"),
            "angular_velocity": ("wx", "wy", "wz")}
_SCALARS = {"time": "time", "kinetic_translation": "kinetic_translation",
            "kinetic_rotation": "kinetic_rotation", "ground_height": "ground_z",
            "contacts": "contacts"}


def compare_trajectories(path, trajectories):
    t = read_csv(path)
    rocks = list(dict.fromkeys(t["body"].tolist()))  # first appearance order
    assert sorted(trajectories.keys()) == sorted(rocks)
    for rock in rocks:
        rows = t["body"] == rock
        got = trajectories[rock]
        for key, column in _SCALARS.items():
            g = np.asarray(got[key])
            assert g.shape == (int(rows.sum()),), f"{rock}.{key}: shape {g.shape}"
            assert same_array(t[column][rows], g), f"trajectory {rock}.{key} differs"
        for key, columns in _VECTORS.items():
            expected = np.column_stack([t[c][rows] for c in columns])
            g = np.asarray(got[key])
            assert g.shape == expected.shape, f"{rock}.{key}: shape {g.shape}"
            assert same_array(expected, g), f"trajectory {rock}.{key} differs"
        assert np.asarray(got["contacts"]).dtype == np.int64


def compare_run_with_folder(r, folder):
    """Asserts that the Result r holds the numbers of the CLI's output folder."""
    folder = Path(folder)
    summary = load_json(folder / "summary.json")
    assert without(r.summary, WALL_KEYS) == without(summary, WALL_KEYS)

    history, units = read_csv_with_units(folder / "history.csv")
    assert_columns_equal(history, r.history, "history")
    assert r.history_units == units

    bond_history, units = read_csv_with_units(folder / "bond_history.csv")
    assert_columns_equal(bond_history, r.bond_history, "bond_history")
    assert r.bond_history_units == units

    assert_columns_equal(read_csv(folder / "bonds.csv"), r.bonds, "bonds")

    if (folder / "trajectory.csv").exists():
        compare_trajectories(folder / "trajectory.csv", r.trajectories)
    else:
        assert r.trajectories == {}

    if (folder / "shape_at_peak.csv").exists():
        assert r.shape_at_peak is not None
        assert_columns_equal(read_csv(folder / "shape_at_peak.csv"), r.shape_at_peak,
                             "shape_at_peak")
    else:
        assert r.shape_at_peak is None


@pytest.mark.parametrize("scenario", EXAMPLES, ids=[f"{p.parent.name}/{p.name}" for p in EXAMPLES])
def test_example_in_process_equals_cli(stemdem, scenario, tmp_path):
    cli = _start_cli(scenario, tmp_path / "cli")
    try:
        r = stemdem.run(str(scenario))
    finally:
        _wait(cli)
    assert r.out is None and r.files == []
    compare_run_with_folder(r, tmp_path / "cli")


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*") if p.is_file())


def test_run_with_out_writes_the_cli_files(stemdem, examples, tmp_path):
    scenario = examples / "drop_weight_break.toml"
    cli_dir = run_cli(scenario, tmp_path / "cli")
    r = stemdem.run(str(scenario), out=str(tmp_path / "py"))
    py_dir = tmp_path / "py"
    assert _files(py_dir) == _files(cli_dir)
    assert "paraview/stems.pvd" in _files(py_dir)
    for name in _files(cli_dir):
        if name in ("manifest.json", "summary.json"):
            continue
        assert (py_dir / name).read_bytes() == (cli_dir / name).read_bytes(), name
    assert (without(load_json(py_dir / "summary.json"), WALL_KEYS)
            == without(load_json(cli_dir / "summary.json"), WALL_KEYS))
    # The Result of a run with out= holds the same numbers as the files it wrote.
    compare_run_with_folder(r, py_dir)
