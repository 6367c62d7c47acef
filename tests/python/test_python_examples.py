# The scripts of examples/python run and say what is true. breaking_height.py's bracket of the
# breaking drop height at the file's MOR is checked by the command line: the drop weight released
# from its lower end leaves the stem whole, from its upper end breaks it. step_by_step.py checks
# its replay after a restore and its stepped result against stemdem.run itself, and says so.
import os
import re
import subprocess
import sys

from conftest import cli, load_json


def run_script(source_dir, name, *args):
    env = dict(os.environ)
    done = subprocess.run([sys.executable, str(source_dir / "examples" / "python" / name), *args],
                          capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_breaking_height_brackets_the_height_at_which_the_cli_breaks_the_stem(stemdem, source_dir, tmp_path):
    out = run_script(source_dir, "breaking_height.py", "--mor", "51", "--out", str(tmp_path / "b.png"))
    assert (tmp_path / "b.png").stat().st_size > 0
    row = re.search(r"^\s*51\.0\s+([0-9.]+)\s+([0-9.]+)", out, re.M)
    assert row, out
    holds, breaks = float(row.group(1)), float(row.group(2))
    assert 0.0 < breaks - holds <= 0.01 + 1e-9
    for height, broken in ((holds, False), (breaks, True)):
        sc = stemdem.Scenario(source_dir / "examples" / "drop_weight_break.toml")
        sc["bodies.impactor.drop_height"] = height
        scenario = tmp_path / f"h{height}.toml"
        scenario.write_text(sc.to_toml())
        cli("run", str(scenario), "--out", str(tmp_path / f"run{height}"), "-q")
        failures = load_json(tmp_path / f"run{height}" / "summary.json")["failures"]
        assert (len(failures) > 0) == broken, (height, failures)


def test_step_by_step_replays_identically_and_equals_run(source_dir, tmp_path):
    out = run_script(source_dir, "step_by_step.py", "--out", str(tmp_path / "s.png"))
    assert (tmp_path / "s.png").stat().st_size > 0
    assert re.search(r"replay after restore identical to the first pass at step \d+: True", out), out
    assert "Result of the stepped Simulation identical to stemdem.run: True" in out, out
