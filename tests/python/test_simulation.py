# stemdem.Simulation, stepped by hand (docs/python.md, "Simulation"). Truth: a
# stepped run ends exactly as stemdem.run (and the CLI) end; the state at t = 0 is the scenario's
# (node positions x0, y0, z0 of the CLI's shape_at_peak.csv, body positions and drop speeds of the
# TOML); checkpoints continue bit-identically; time = steps x time step.

import math
import tomllib

import numpy as np
import pytest

from conftest import WALL_KEYS, assert_columns_equal, load_json, read_csv, run_cli, without


@pytest.fixture
def drop(examples):
    return examples / "drop_weight_break.toml"


@pytest.fixture(scope="module")
def reference(stemdem, examples):
    return stemdem.run(examples / "drop_weight_break.toml")


def assert_same_result(a, b):
    assert without(a.summary, WALL_KEYS) == without(b.summary, WALL_KEYS)
    assert_columns_equal(b.history, a.history, "history")
    assert_columns_equal(b.bond_history, a.bond_history, "bond_history")
    assert_columns_equal(b.bonds, a.bonds, "bonds")
    assert a.failures == b.failures and a.yields == b.yields


def check_clock(sim):
    assert math.isclose(sim.time, sim.step_count * sim.time_step, rel_tol=1e-12, abs_tol=0.0) \
        or sim.step_count == 0 and sim.time == 0.0


def test_stepped_in_pieces_equals_run(stemdem, drop, reference):
    sim = stemdem.Simulation(drop)
    assert sim.step_count == 0 and sim.time == 0.0 and not sim.done
    assert sim.time_step == reference.time_step
    assert sim.steps_planned == reference.steps
    # end_time: the scenario's duration, or the time of the last planned step (docs/python.md does
    # not say which; Result.end_time is the latter).
    duration = stemdem.Scenario(drop)["simulation.duration"]
    assert sim.end_time == duration or \
        math.isclose(sim.end_time, sim.steps_planned * sim.time_step, rel_tol=1e-12)
    assert (sim.steps_planned - 1) * sim.time_step < duration <= sim.steps_planned * sim.time_step
    pieces = [1, 7, 100, 3, 1000, 13, 2, 555]
    k, total = 0, 0
    while sim.step_count < sim.steps_planned // 3:
        n = pieces[k % len(pieces)]
        before = sim.step_count
        taken = sim.step(n)
        assert taken == n == sim.step_count - before
        total += taken
        k += 1
        check_clock(sim)
    mid = sim.result()  # as if it ended here; the simulation goes on
    assert mid.steps == sim.step_count
    t = 0.6 * sim.end_time
    taken = sim.run_until(t)
    total += taken
    assert sim.time >= t and (sim.step_count - 1) * sim.time_step < t * (1 + 1e-12)
    check_clock(sim)
    while not sim.done:
        before = sim.step_count
        taken = sim.step(977)
        assert taken == min(977, sim.steps_planned - before)
        total += taken
    assert total == sim.step_count == sim.steps_planned
    assert sim.step(5) == 0 and sim.run_until(2 * sim.end_time) == 0
    assert_same_result(sim.result(), reference)
    # The partial result is the beginning of the whole run.
    rows = mid.history["time"].size
    assert rows >= 2
    for name, column in mid.history.items():
        assert np.array_equal(column[:rows - 1], reference.history[name][:rows - 1]), name


def test_run_until_then_run(stemdem, drop, reference):
    sim = stemdem.Simulation(drop)
    sim.run_until(0.3 * sim.end_time)
    r = sim.run()
    assert sim.done and sim.step_count == sim.steps_planned
    assert_same_result(r, reference)
    assert_same_result(sim.result(), reference)


def test_views_at_t0_are_the_scenario(stemdem, drop, tmp_path):
    with open(drop, "rb") as f:
        t = tomllib.load(f)
    sim = stemdem.Simulation(drop)
    info = stemdem.Scenario(drop).info()
    nodes, bonds = info["nodes"], info["bonds"]
    assert len(sim.stems) == 1  # segments = 22: 23 nodes, 22 bonds
    stem = {"name": "stem", "first_node": 0, "node_count": 23, "first_bond": 0, "bond_count": 22}
    assert {k: sim.stems[0][k] for k in stem} == stem
    assert nodes == 23 and bonds == 22
    assert sim.bodies == [b["name"] for b in t["bodies"]]
    assert sim.positions.shape == (nodes, 3) and sim.positions.dtype == np.float64
    assert sim.velocities.shape == (nodes, 3)
    assert sim.angular_velocities.shape == (nodes, 3)
    assert sim.body_positions.shape == (len(t["bodies"]), 3)
    assert sim.body_velocities.shape == (len(t["bodies"]), 3)
    assert set(sim.bond_states) >= {"normal_force", "twist_moment", "bending_moment_y",
                                    "bending_moment_z", "envelope", "plastic_work", "yielded",
                                    "broken"}
    for name, v in sim.bond_states.items():
        assert v.shape == (bonds,), name
    assert sim.bond_states["broken"].dtype == np.bool_ and not sim.bond_states["broken"].any()
    # Nodes at rest at their initial places: x0, y0, z0 of the CLI's shape_at_peak.csv.
    shape = read_csv(run_cli(drop, tmp_path / "cli") / "shape_at_peak.csv")
    x0 = np.column_stack([shape["x0"], shape["y0"], shape["z0"]])
    assert np.array_equal(sim.positions, x0)
    assert np.array_equal(shape["node"], np.arange(nodes))
    # The stem from start to end in 22 equal segments.
    assert np.allclose(sim.positions[:, 0], np.linspace(0.0, 1.1, 23), rtol=0, atol=1e-14)
    assert not sim.velocities.any() and not sim.angular_velocities.any()
    # Bodies where the TOML puts them; the weight falls at sqrt(2 g h) from drop_height = 1 m.
    for k, b in enumerate(t["bodies"]):
        assert list(sim.body_positions[k]) == b["position"]
    impactor = sim.bodies.index("impactor")
    v = sim.body_velocities[impactor]
    assert v[0] == 0 and v[1] == 0 and math.isclose(v[2], -math.sqrt(2 * 9.81 * 1.0), rel_tol=1e-12)
    assert not sim.body_velocities[sim.bodies.index("support_left")].any()
    assert math.isclose(sim.energy["kinetic_bodies"], 0.5 * 20.0 * 2 * 9.81, rel_tol=1e-12)


def test_views_are_read_only(stemdem, drop):
    sim = stemdem.Simulation(drop)
    views = [sim.positions, sim.velocities, sim.angular_velocities, sim.body_positions,
             sim.body_velocities, *sim.bond_states.values()]
    for v in views:
        assert not v.flags.writeable
        with pytest.raises(ValueError):
            v[0] = v[0]
    with pytest.raises(ValueError):
        sim.positions[:] = 0.0
    with pytest.raises(ValueError):
        sim.bond_states["broken"][0] = True
    assert sim.time == 0.0 and not sim.bond_states["broken"].any()


def test_views_follow_the_state(stemdem, drop):
    sim = stemdem.Simulation(drop)
    z0 = np.array(sim.body_positions)
    impactor = sim.bodies.index("impactor")
    sim.step(5)
    # Before contact the weight falls freely (the 0.1 mm gap at 4.4 m/s takes 23 us > 5 steps
    # of 2.4 us): z - z0 = v0 t - g t^2 / 2, up to the integrator's first-order term g dt t.
    t, dt, g = sim.time, sim.time_step, 9.81
    v0 = -math.sqrt(2 * g * 1.0)
    dz = sim.body_positions[impactor][2] - z0[impactor][2]
    assert abs(dz - (v0 * t - 0.5 * g * t * t)) <= g * dt * t
    assert abs(dz - v0 * t) > 0.0  # gravity acted
    assert sim.step_count == 5


def test_energy_at_the_end_is_the_summary(stemdem, drop, reference):
    sim = stemdem.Simulation(drop)
    sim.run()
    e = sim.energy
    common = set(e) & set(reference.energy)
    assert {"kinetic_translation", "plastic_work", "fracture_released"} <= common
    for k in common:
        assert e[k] == reference.energy[k], k


def test_checkpoint_restore_continues_identically(stemdem, drop, reference):
    sim = stemdem.Simulation(drop)
    sim.run_until(0.4 * sim.end_time)
    cp = sim.checkpoint()
    assert cp.step == sim.step_count and cp.time == sim.time
    first = sim.run()
    sim.restore(cp)
    assert sim.step_count == cp.step and sim.time == cp.time and not sim.done
    second = sim.run()
    assert_same_result(first, second)
    assert_same_result(second, reference)


def test_checkpoint_bytes_round_trip(stemdem, drop, reference):
    sc = stemdem.Scenario(drop)
    sim = stemdem.Simulation(sc)
    sim.step(4321)
    cp = sim.checkpoint()
    data = bytes(cp)
    assert isinstance(data, bytes) and data == cp.to_bytes() and len(data) > 0
    back = stemdem.Checkpoint.from_bytes(data, sc)
    assert back.step == cp.step == 4321 and back.time == cp.time
    assert bytes(back) == data
    other = stemdem.Simulation(sc)
    other.restore(back)
    assert other.step_count == 4321
    assert np.array_equal(other.positions, sim.positions)
    assert_same_result(other.run(), reference)


def test_checkpoint_bytes_are_the_cli_checkpoint_file(stemdem, drop, tmp_path):
    # The CLI writes DIR/checkpoint.bin at the end of a run with a checkpoint interval.
    from conftest import cli
    cli("run", drop, "--out", tmp_path / "cli", "-q", "--checkpoint-interval", "0.01")
    data = (tmp_path / "cli" / "checkpoint.bin").read_bytes()
    summary = load_json(tmp_path / "cli" / "summary.json")
    sc = stemdem.Scenario(drop)
    cp = stemdem.Checkpoint.from_bytes(data, sc)
    assert cp.step == summary["steps"] and cp.time == summary["end_time"]
    sim = stemdem.Simulation(sc)
    sim.restore(cp)
    assert sim.done and sim.step_count == summary["steps"]
