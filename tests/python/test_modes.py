# stemdem.modes() (docs/python.md, "modes") and the Result's stop_reason and probes. Truth: the
# CLI's modes.csv and mode_shapes.csv for the same scenario (the binding computes nothing of its
# own), Euler-Bernoulli's first cantilever frequency f1 = 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A))
# as a bound on the physics (the model's shear and rotary inertia lower it by about 2 % at
# L / d = 12.5); summary.json for stop_reason.

import math

import numpy as np

from conftest import cli, load_json, read_csv


def test_modes_are_the_cli_modes(stemdem, examples, tmp_path):
    scenario = examples / "cantilever_tip_load.toml"
    cli("modes", scenario, "--count", 4, "--out", tmp_path / "cli", "--quiet")
    table = read_csv(tmp_path / "cli" / "modes.csv")
    shapes = read_csv(tmp_path / "cli" / "mode_shapes.csv")
    r = stemdem.modes(scenario, count=4, out=tmp_path / "py")
    assert len(r["modes"]) == 4
    assert r["free_dofs"] > 0 and r["held_dofs"] == 6  # the clamped root node
    for k, mode in enumerate(r["modes"]):
        assert mode["frequency"] == table["frequency_hz"][k]
        assert mode["period"] == table["period_s"][k]
        assert mode["motion"] == table["motion"][k]
        assert mode["shares"]["twist"] == table["twist_share"][k]
        rows = shapes["mode"] == k + 1
        got = mode["shape"]
        assert got.shape == (int(rows.sum()), 6)
        for c, name in enumerate(["dx", "dy", "dz", "rx", "ry", "rz"]):
            assert np.array_equal(got[:, c], shapes[name][rows]), name
    # The files the folder run wrote are the CLI's.
    assert sorted(r["files"]) == sorted(["modes.csv", "mode_shapes.csv", "paraview/modes.pvd"])
    assert (tmp_path / "py" / "modes.csv").read_bytes() == (tmp_path / "cli" / "modes.csv").read_bytes()
    # E = 13 GPa, rho = 900 kg/m^3, d = 0.08 m, L = 1 m.
    f1 = 1.8751**2 / (2 * math.pi) * math.sqrt(13e9 * 0.08**2 / (16 * 900))
    assert r["modes"][0]["motion"].startswith("bending")
    assert 0.96 * f1 < r["modes"][0]["frequency"] < f1


def test_modes_without_out_write_nothing(stemdem, examples, tmp_path):
    r = stemdem.modes(examples / "cantilever_tip_load.toml", count=2)
    assert r["out"] is None and r["files"] == []
    assert len(r["modes"]) == 2


def test_a_static_run_gives_its_stop_reason(stemdem, examples, tmp_path):
    sc = stemdem.Scenario(examples / "press_three_point.toml")
    sc["simulation.solver"] = "static"
    sc["output.vtk_interval"] = 1.0
    r = stemdem.run(sc, out=tmp_path / "py")
    s = load_json(tmp_path / "py" / "summary.json")
    assert r.stop_reason.startswith("no equilibrium after the failure of bond")
    assert r.stop_reason == s["stop_reason"]
    assert r.stopped_after_failure
    # A dynamic run ends by its duration or stop_after_failure: no reason of its own.
    assert stemdem.run(examples / "three_point_bending.toml").stop_reason == ""


def test_extra_probes_are_in_the_result(stemdem, examples, tmp_path):
    assert stemdem.run(examples / "three_point_bending.toml").probes == []  # none in the file
    scenario = tmp_path / "with_probes.toml"
    scenario.write_text((examples / "three_point_bending.toml").read_text() + """
[[output.probes]]
name = "supports"
stem = "stem"
nodes = [0, -1]
direction = [0, 0, 1]
""")
    r = stemdem.run(scenario, out=tmp_path / "py")
    s = load_json(tmp_path / "py" / "summary.json")
    assert [p["name"] for p in r.probes] == ["supports"]
    assert r.probes[0]["peak_load"] == s["probes"]["supports"]["peak_load"]
    assert r.probes[0]["deflection_at_peak"] == s["probes"]["supports"]["deflection_at_peak"]
    # The supports carry the whole press load: at the press's peak they push up by as much.
    assert math.isclose(r.probes[0]["peak_load"], r.peak_load, rel_tol=1e-3)
