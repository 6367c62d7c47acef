# stemdem.run() and its Result (docs/python.md, "run", "Result", "Errors"). Truth: the
# CLI's summary.json, bonds.csv and messages for the same scenario file; closed forms for the
# bookkeeping (kinetic energy m g h of a drop, steps x time step = end time).
#   - Result attributes == the summary's fields, failures == summary["failures"];
#   - progress: called about once a second of wall time from the calling thread;
#   - an unstable run raises SimulationError with the CLI's text after "simulation failed: ";
#   - Ctrl-C (SIGINT) raises KeyboardInterrupt at the next step, and out= keeps a checkpoint.

import math
import os
import pty
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import conftest
from conftest import WALL_KEYS, cli, load_json, read_csv, run_cli, without


@pytest.fixture
def drop(examples):
    return examples / "drop_weight_break.toml"


@pytest.fixture
def drop_cli(drop, tmp_path):
    folder = run_cli(drop, tmp_path / "cli")
    return load_json(folder / "summary.json"), read_csv(folder / "bonds.csv")


def test_result_attributes_are_the_summary(stemdem, drop, drop_cli):
    s, _ = drop_cli
    r = stemdem.run(drop)
    assert r.peak_load == s["peak_load"]
    assert r.deflection_at_peak == s["deflection_at_peak"]
    assert r.elastic_stiffness == s["elastic_stiffness"]
    assert r.first_yield_load == s["first_yield"]["load"]
    assert r.first_yield_time == s["first_yield"]["time"]
    assert r.end_time == s["end_time"]
    assert r.steps == s["steps"] and isinstance(r.steps, int)
    assert r.time_step == s["time_step"]["dt"]
    assert r.stopped_after_failure is s["stopped_after_failure"] is False
    assert r.bodies == s["bodies"]
    assert r.energy == s["energy"]
    assert r.verdicts == [] and r.verdict is None  # no [verdict] in this scenario
    assert r.wall_seconds > 0 and r.wall_seconds == r.summary["wall_time"]
    assert math.isclose(r.end_time, r.steps * r.time_step, rel_tol=1e-12)
    # The drop weight of 20 kg released from 1 m: m g h.
    assert math.isclose(r.bodies[0]["kinetic_energy_initial"], 20.0 * 9.81 * 1.0, rel_tol=1e-12)


def test_failures_and_yields(stemdem, drop, drop_cli):
    s, bonds = drop_cli
    r = stemdem.run(drop)
    assert r.broken is True and len(r.failures) == len(s["failures"]) >= 1
    for got, f in zip(r.failures, s["failures"]):
        assert got["stem"] == f["stem"] == "stem"
        assert got["bond"] == f["bond"] and isinstance(got["bond"], int)
        assert got["time"] == f["time"]
        assert tuple(got["position"]) == tuple(f["position"])
    times = [f["time"] for f in r.failures]
    assert times == sorted(times)
    # The broken bonds of bonds.csv are the failures, at their times.
    broken = bonds["broken"] == 1
    assert sorted(zip(bonds["stem"][broken], bonds["bond"][broken].astype(int))) == \
        sorted((f["stem"], f["bond"]) for f in r.failures)
    for f in r.failures:
        row = (bonds["stem"] == f["stem"]) & (bonds["bond"] == f["bond"])
        assert bonds["broken_time"][row][0] == f["time"]
    # Yields: once per bond that yielded (bonds.csv), the first one at summary's first_yield.
    assert sorted((y["stem"], y["bond"]) for y in r.yields) == \
        sorted(zip(bonds["stem"][bonds["yielded"] == 1], bonds["bond"][bonds["yielded"] == 1]
                   .astype(int)))
    assert min(y["time"] for y in r.yields) == s["first_yield"]["time"] == r.yields[0]["time"]
    assert [y["time"] for y in r.yields] == sorted(y["time"] for y in r.yields)


def test_a_run_without_failure(stemdem, examples):
    r = stemdem.run(examples / "drop_weight_impact.toml")
    assert r.broken is False and r.failures == []
    assert not any(r.bonds["broken"])


def test_bonds_dtypes(stemdem, drop):
    r = stemdem.run(drop)
    assert r.bonds["stem"].dtype.kind in "US"
    for k in ("bond", "node_i", "node_j"):
        assert r.bonds[k].dtype == np.int64
    for k in ("midpoint_x", "plastic_work"):
        assert r.bonds[k].dtype == np.float64
    for k in ("yielded", "broken"):
        assert r.bonds[k].dtype == np.bool_
    assert r.history["time"].dtype == np.float64 and r.history["time"].ndim == 1
    assert list(r.history)[:3] == ["time", "load", "deflection"]
    assert r.history_units["time"] == "s" and r.history_units["load"] == "N"


def test_verdicts_are_the_summary(stemdem, examples, tmp_path):
    text = (examples / "rockfall" / "sphere_into_log.toml").read_text()
    assert text.count("duration = 4.5 ") == 1
    path = tmp_path / "short.toml"
    path.write_text(text.replace("duration = 4.5 ", "duration = 0.3 "))
    s = load_json(run_cli(path, tmp_path / "cli") / "summary.json")
    r = stemdem.run(str(path))
    assert r.verdicts == s["verdicts"] and len(r.verdicts) == 1
    assert r.verdict == s["verdict"]


# --- progress ------------------------------------------------------------------------------

def _long_scenario(stemdem, path, wall_target):
    """The scenario with its duration stretched to about wall_target seconds of this machine."""
    sc = stemdem.Scenario(path)
    r = stemdem.run(sc)
    duration = sc["simulation.duration"] * wall_target / max(r.wall_seconds, 0.02)
    sc["simulation.duration"] = min(duration, 5.0)
    return sc


def test_progress_is_called_about_once_a_second(stemdem, drop):
    sc = _long_scenario(stemdem, drop, 3.0)
    calls, threads = [], []

    def progress(p):
        calls.append((p.time, p.end_time, p.step, p.steps_per_second, p.wall_seconds,
                      p.seconds_left))
        threads.append(threading.get_ident())

    r = stemdem.run(sc, progress=progress)
    assert r.wall_seconds > 2.0, "the run is too short to test the progress"
    assert 1 <= len(calls) <= r.wall_seconds + 2
    assert set(threads) == {threading.get_ident()}
    for t, end, step, rate, wall, left in calls:
        assert 0 <= t <= end and end == pytest.approx(r.end_time, rel=1e-12)
        assert 0 < step <= r.steps
        assert math.isclose(t, step * r.time_step, rel_tol=1e-12)
        assert rate > 0 and 0 < wall <= r.wall_seconds and left >= 0
    steps = [c[2] for c in calls]
    walls = [c[4] for c in calls]
    assert steps == sorted(steps) and walls == sorted(walls)
    assert all(b - a > 0.5 for a, b in zip(walls, walls[1:]))  # about once a second


class Stop(Exception):
    pass


def test_an_exception_in_progress_stops_the_run(stemdem, drop):
    sc = _long_scenario(stemdem, drop, 4.0)
    seen = []

    def progress(p):
        seen.append(p.step)
        raise Stop("enough")

    t0 = time.monotonic()
    with pytest.raises(Stop, match="enough"):
        stemdem.run(sc, progress=progress)
    assert len(seen) == 1
    assert time.monotonic() - t0 < 3.0  # stopped at the first call, not at the end (~4 s)


def test_progress_true_prints_the_cli_progress(stemdem, drop):
    # The CLI draws its bar on a terminal after 2 s of wall time (a plain line every 5 s
    # otherwise): stderr is a pseudo-terminal here, and the run lasts about 4 s.
    sc = _long_scenario(stemdem, drop, 4.0)
    script = textwrap.dedent(f"""
        import stemdem
        sc = stemdem.Scenario.from_toml({sc.to_toml()!r}, name={str(drop)!r})
        r = stemdem.run(sc, progress=True)
        print("wall", r.wall_seconds, flush=True)
    """)
    master, slave = pty.openpty()
    try:
        p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                             stderr=slave, text=True)
        os.close(slave)
        out, _ = p.communicate(timeout=120)
        err = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            err += chunk
    finally:
        os.close(master)
    assert p.returncode == 0, err
    assert float(out.split()[1]) > 2.0, "the run is too short to draw the bar"
    err = err.decode()
    # The CLI's bar (on a terminal) or its plain line (main.cpp progress_printer).
    bar = r"\[[#.]{30}\] +[0-9.]+%  t = \S+/\S+ s  \S+ steps/s  .* left"
    line = r"progress: [0-9.]+% t = \S+/\S+ s, \S+ steps/s, about .* left"
    assert re.search(bar, err) or re.search(line, err), err


# --- errors ------------------------------------------------------------------------------

UNSTABLE = """
[scenario]
name = "a Hertz impact at 100 m/s with a step that does not resolve it"
[simulation]
duration = 0.01
gravity = [0, 0, 0]
time_step = 5e-4        # [s] below the limit computed at an overlap of R/10, far above the
                        # contact period at the overlap 100 m/s gives
[[bodies]]
name = "ground"
shape = "plane"
material = "soil"
position = [0, 0, 0]
normal = [0, 0, 1]
[[bodies]]
name = "rock"
shape = "sphere"
material = "granite"
motion = "free"
position = [0, 0, 0.31]
radius = 0.3
density = 2650
velocity = [0, 0, -100]
[[contact_laws]]
materials = ["granite", "soil"]
law = "hertz"
effective_modulus = 1e10
restitution = 1.0
"""


def test_an_unstable_run_raises_simulation_error_with_the_cli_text(stemdem, tmp_path):
    path = tmp_path / "unstable.toml"
    path.write_text(UNSTABLE)
    p = cli("run", path, "--out", tmp_path / "out", "-q", check=False)
    assert p.returncode != 0 and p.stderr.startswith("simulation failed: "), p.stderr
    expected = p.stderr[len("simulation failed: "):].rstrip("\n")
    with pytest.raises(stemdem.SimulationError) as e:
        stemdem.run(str(path))
    assert str(e.value) == expected
    assert "unstable" in str(e.value)
    with pytest.raises(stemdem.SimulationError) as e:
        stemdem.Simulation(str(path)).run()
    assert str(e.value) == expected
    assert not isinstance(e.value, stemdem.InputError)


def test_a_time_step_above_the_limit_is_an_input_error(stemdem, drop):
    sc = stemdem.Scenario(drop)
    with pytest.raises(stemdem.InputError) as e:
        sc["simulation.time_step"] = 1e-3
    assert "stability limit" in str(e.value)


# --- out= ---------------------------------------------------------------------------------

def test_out_writes_the_files_listed(stemdem, drop, tmp_path):
    out = tmp_path / "py"
    r = stemdem.run(drop, out=out)
    assert r.out == str(out)
    listed = set(r.files)
    for name in listed:
        assert (out / name).is_file(), name
    top = {p.name for p in out.iterdir() if p.is_file()}
    assert top == {n for n in listed if "/" not in n}
    for name in ("summary.json", "history.csv", "bonds.csv", "bond_history.csv", "manifest.json",
                 "scenario.toml", "shape_at_peak.csv"):
        assert name in listed
    # The CLI lists the same files in its "wrote in DIR: ..." line.
    p = cli("run", drop, "--out", tmp_path / "cli")
    line = next(l for l in p.stdout.splitlines() if "wrote in" in l)
    assert set(line.split(": ", 1)[1].split(", ")) == {n for n in listed if "/" not in n}
    assert without(load_json(out / "summary.json"), WALL_KEYS) == without(r.summary, WALL_KEYS)


# --- Ctrl-C ------------------------------------------------------------------------------

CTRL_C = """
import sys, stemdem
sc = stemdem.Scenario(sys.argv[1])
sc["simulation.duration"] = 100 * sc["simulation.duration"]  # minutes: stopped long before
print("started", flush=True)
stemdem.run(sc, out=sys.argv[2] if len(sys.argv) > 2 else None)
print("finished", flush=True)
"""


@pytest.mark.parametrize("with_out", [False, True], ids=["no_out", "out"])
def test_ctrl_c_raises_keyboard_interrupt(drop, tmp_path, with_out):
    args = [sys.executable, "-c", CTRL_C, str(drop)]
    if with_out:
        args.append(str(tmp_path / "out"))
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ.copy())
    try:
        assert p.stdout.readline() == "started\n"
        time.sleep(0.5)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
        stopped_in = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert "finished" not in out
    assert p.returncode in (-signal.SIGINT, 1), (p.returncode, err)
    assert "KeyboardInterrupt" in err, err
    assert stopped_in < 5.0
    if with_out:
        assert (tmp_path / "out" / "checkpoint.bin").is_file()


def test_checkpoint_interval_writes_the_cli_checkpoint(stemdem, drop, tmp_path):
    cli("run", drop, "--out", tmp_path / "cli", "-q", "--checkpoint-interval", "0.01")
    r = stemdem.run(drop, out=tmp_path / "py", checkpoint_interval=0.01)
    assert "checkpoint.bin" in r.files
    # A checkpoint holds the wall time of the run so far (a double, run/recorder.hpp) and ends
    # with a checksum (8 bytes): two runs of the CLI differ in those bytes alone. Everything else
    # is the same state.
    a = (tmp_path / "py" / "checkpoint.bin").read_bytes()
    b = (tmp_path / "cli" / "checkpoint.bin").read_bytes()
    assert len(a) == len(b) > 1000
    differ = np.flatnonzero(np.frombuffer(a, np.uint8) != np.frombuffer(b, np.uint8))
    body = differ[differ < len(a) - 8]
    assert body.size == 0 or body[-1] - body[0] < 8, differ
    assert (tmp_path / "py" / "history.csv").read_bytes() == \
        (tmp_path / "cli" / "history.csv").read_bytes()


def test_an_interrupted_run_resumes_with_the_cli(drop, tmp_path):
    # Interrupted by SIGINT in Python, continued by `stemdem run --resume DIR`: the outputs are
    # those of the same scenario run straight through by the CLI.
    script = CTRL_C.replace("100 * sc", "10 * sc")
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", script, str(drop), str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline() == "started\n"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert "KeyboardInterrupt" in err, err
    assert (out / "checkpoint.bin").is_file()
    interrupted = load_json(out / "summary.json")
    straight = tmp_path / "straight.toml"
    straight.write_text((out / "scenario.toml").read_text())
    cli("run", "--resume", out, "-q")
    cli("run", straight, "--out", tmp_path / "straight", "-q")
    resumed, whole = load_json(out / "summary.json"), load_json(tmp_path / "straight" / "summary.json")
    assert interrupted["steps"] < resumed["steps"] == whole["steps"]
    not_result = WALL_KEYS + ("inputs.scenario_file",)
    assert without(resumed, not_result) == without(whole, not_result)
    for name in ("history.csv", "bonds.csv", "bond_history.csv"):
        assert (out / name).read_bytes() == (tmp_path / "straight" / name).read_bytes(), name
