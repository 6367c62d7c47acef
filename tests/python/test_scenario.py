# stemdem.Scenario (docs/python.md, "Scenario"): the constructors, key paths, edits,
# errors and round trips. Truth: the TOML text itself (read with Python's tomllib), the same edit
# made in the text and run, and the CLI's messages and header for the same file.
#   - sc[path] = v then run  ==  the TOML with the value replaced, run (summaries equal);
#   - InputError's str      ==  what `stemdem run FILE` prints after "error: ";
#   - info()                ==  the header `stemdem run` prints before it runs.

import math
import re
import signal
import subprocess
import tomllib

import pytest

import conftest
from conftest import WALL_KEYS, cli, without

# Where the scenario came from is not a result: a scenario read from text or a dict names
# another file than the same scenario read from its file.
NOT_RESULT = WALL_KEYS + ("inputs.scenario_file",)


@pytest.fixture
def drop(examples):
    return examples / "drop_weight_break.toml"


def summary(stemdem, sc):
    return without(stemdem.run(sc).summary, NOT_RESULT)


def contains(expected, got, where=""):
    """Every key of the TOML table `expected` is in `got` with the same value."""
    if isinstance(expected, dict):
        assert isinstance(got, dict), where
        for k, v in expected.items():
            assert k in got, f"{where}.{k} missing"
            contains(v, got[k], f"{where}.{k}")
    elif isinstance(expected, list) and expected and isinstance(expected[0], dict):
        assert isinstance(got, list) and len(got) == len(expected), where
        for k, (e, g) in enumerate(zip(expected, got)):
            contains(e, g, f"{where}[{k}]")
    else:
        assert got == expected, f"{where}: {got!r} != {expected!r}"


# --- constructors --------------------------------------------------------------------------

def test_constructors_read_the_same_scenario(stemdem, drop):
    a = stemdem.Scenario(str(drop))
    b = stemdem.Scenario.from_file(drop)  # os.PathLike
    c = stemdem.Scenario.from_toml(drop.read_text(), name=str(drop))
    d = stemdem.Scenario.from_dict(a.to_dict())
    assert a.name == str(drop)
    for other in (b, c, d):
        assert other.to_dict() == a.to_dict()
    assert stemdem.Scenario.from_toml(drop.read_text()).name == "<string>"
    assert stemdem.Scenario.from_dict(a.to_dict()).name == "<dict>"


def test_from_dict_of_the_toml_runs_as_the_cli(stemdem, drop, tmp_path):
    with open(drop, "rb") as f:
        d = tomllib.load(f)
    r = stemdem.run(stemdem.Scenario.from_dict(d))
    folder = conftest.run_cli(drop, tmp_path / "cli")
    assert without(r.summary, NOT_RESULT) == without(conftest.load_json(folder / "summary.json"),
                                                     NOT_RESULT)


def test_to_dict_holds_the_toml_values(stemdem, drop):
    with open(drop, "rb") as f:
        d = tomllib.load(f)
    contains(d, stemdem.Scenario(drop).to_dict())


# --- get ---------------------------------------------------------------------------------

def test_get_by_key_path(stemdem, drop):
    with open(drop, "rb") as f:
        t = tomllib.load(f)
    sc = stemdem.Scenario(drop)
    impactor = next(b for b in t["bodies"] if b["name"] == "impactor")
    assert sc["simulation.duration"] == t["simulation"]["duration"]
    assert sc["simulation.time_step"] == "auto"
    assert (sc["materials.fresh_spruce.modulus_of_rupture"]
            == t["materials"]["fresh_spruce"]["modulus_of_rupture"])
    assert sc["materials.fresh_spruce.damping.bending"] == 0.02
    assert sc["bodies.impactor.position"] == impactor["position"]
    assert sc["bodies.impactor.position[2]"] == impactor["position"][2]
    assert sc["bodies.impactor.fixed"] == ["x", "y"]
    assert sc["stems[0].diameter"] == t["stems"][0]["diameter"]
    assert sc["stems.stem.segments"] == 22 and isinstance(sc["stems.stem.segments"], int)
    assert isinstance(sc["bodies[2].mass"], float) and sc["bodies[2].mass"] == 20.0
    contains(t["materials"]["fresh_spruce"], sc["materials.fresh_spruce"])
    assert "simulation.duration" in sc
    assert "bodies.impactor.drop_height" in sc
    assert "simulation.stop_after_failure" not in sc
    assert "bodies.nobody.mass" not in sc


def test_get_of_a_missing_key_raises_key_error_naming_the_keys_there(stemdem, drop):
    sc = stemdem.Scenario(drop)
    with pytest.raises(KeyError) as e:
        sc["simulation.durration"]
    assert "durration" in str(e.value)
    assert "duration" in str(e.value).replace("durration", "")  # the keys there are listed
    with pytest.raises(KeyError):
        sc["bodies.nobody.mass"]
    with pytest.raises(KeyError):
        sc["stems[3].diameter"]


# --- set ---------------------------------------------------------------------------------

EDITS = [
    # path, value, text in the file, the same edit in the text
    ("bodies.impactor.drop_height", 0.5, "drop_height = 1.0 ", "drop_height = 0.5 "),
    ("materials.fresh_spruce.modulus_of_rupture", 45e6, "modulus_of_rupture = 51e6 ",
     "modulus_of_rupture = 45e6 "),
    ("simulation.gravity", 19.62, "gravity = [0, 0, -9.81] ", "gravity = [0, 0, -19.62] "),
    ("bodies.impactor.position[2]", 0.0652, "position = [0.55, 0, 0.0651]",
     "position = [0.55, 0, 0.0652]"),
    ("simulation.stop_after_failure", 0.002, "local_damping = 0.0\n",
     "local_damping = 0.0\nstop_after_failure = 0.002\n"),
]


@pytest.mark.parametrize("path,value,old,new", EDITS, ids=[e[0] for e in EDITS])
def test_an_edit_runs_as_the_edited_toml(stemdem, drop, path, value, old, new):
    text = drop.read_text()
    assert text.count(old) == 1
    edited_text = text.replace(old, new)
    sc = stemdem.Scenario(drop)
    sc[path] = value
    from_text = stemdem.Scenario.from_toml(edited_text, name=str(drop))
    assert sc.to_dict() == from_text.to_dict()
    got = summary(stemdem, sc)
    assert got == summary(stemdem, from_text)
    assert got != summary(stemdem, stemdem.Scenario(drop))  # the edit changed the run


def test_set_values_read_back(stemdem, drop):
    sc = stemdem.Scenario(drop)
    sc["simulation.gravity"] = 19.62  # a number for a vector: its length along its direction
    g = sc["simulation.gravity"]
    assert g[0] == 0 and g[1] == 0 and math.isclose(g[2], -19.62, rel_tol=1e-15)
    sc["bodies.impactor.position[2]"] = 0.07
    assert sc["bodies.impactor.position"] == [0.55, 0, 0.07]
    sc["bodies.impactor.position"] = [0.5, 0, 0.07]
    assert sc["bodies.impactor.position"] == [0.5, 0, 0.07]
    sc["stems[0].segments"] = 11
    assert sc["stems.stem.segments"] == 11
    sc["simulation.stop_after_failure"] = 0.002  # absent from an existing table: added
    assert "simulation.stop_after_failure" in sc and sc["simulation.stop_after_failure"] == 0.002
    sc["scenario.name"] = "renamed"
    assert sc["scenario.name"] == "renamed"
    # The drop height sets the impact speed sqrt(2 g h) of a weight released at rest.
    sc["bodies.impactor.drop_height"] = 0.5
    sc["simulation.duration"] = 1e-4
    r = stemdem.run(sc)
    assert math.isclose(r.bodies[0]["kinetic_energy_initial"], 20.0 * 19.62 * 0.5, rel_tol=1e-12)


def test_set_with_a_missing_parent_raises_key_error(stemdem, drop):
    sc = stemdem.Scenario(drop)
    before = sc.to_dict()
    with pytest.raises(KeyError):
        sc["bodies.nobody.mass"] = 1.0
    with pytest.raises(KeyError):
        sc["stems[3].diameter"] = 0.1
    assert sc.to_dict() == before


def test_set_of_a_misspelt_key_is_refused_with_a_suggestion(stemdem, drop):
    sc = stemdem.Scenario(drop)
    before = sc.to_dict()
    with pytest.raises((KeyError, stemdem.InputError)) as e:
        sc["materials.fresh_spruce.modulus_of_ruptur"] = 45e6
    assert "did you mean" in str(e.value) and "modulus_of_rupture" in str(e.value)
    assert sc.to_dict() == before
    assert "materials.fresh_spruce.modulus_of_ruptur" not in sc


BAD_VALUES = [
    ("materials.fresh_spruce.modulus_of_rupture", -1, "-1"),
    ("materials.fresh_spruce.youngs_modulus", "big", "big"),
    ("stems[0].segments", 0, "0"),
    ("simulation.time_step", 1e-3, "0.001"),  # above the stability limit: a compile rule
]


@pytest.mark.parametrize("path,value,text", BAD_VALUES, ids=[f"{p}={v}" for p, v, _ in BAD_VALUES])
def test_a_bad_value_raises_input_error_and_leaves_the_scenario(stemdem, drop, path, value, text):
    sc = stemdem.Scenario(drop)
    before, toml_before, old = sc.to_dict(), sc.to_toml(), sc[path]
    with pytest.raises(stemdem.InputError) as e:
        sc[path] = value
    message = str(e.value)
    assert f"'{path}'" in message, message  # the key, as the CLI names it: key 'a.b'
    assert e.value.key == path
    assert f"got {text}" in message or f'got a string "{text}"' in message, message
    assert "expected" in message or "use a step below" in message, message  # what would do
    assert sc.to_dict() == before and sc.to_toml() == toml_before and sc[path] == old


# --- errors as the CLI prints them ----------------------------------------------------------

BAD_FILES = [
    ("modulus_of_rupture = 51e6 ", "modulus_of_rupture = -1 ",
     "materials.fresh_spruce.modulus_of_rupture"),
    ("modulus_of_rupture = 51e6 ", 'modulus_of_rupture = "big" ',
     "materials.fresh_spruce.modulus_of_rupture"),
    ("modulus_of_rupture = 51e6 ", "modulus_of_ruptur = 51e6 ",
     "materials.fresh_spruce.modulus_of_ruptur"),
    ('time_step = "auto"', "time_step = 1e-3", "simulation.time_step"),
]


@pytest.mark.parametrize("old,new,key", BAD_FILES, ids=[b[1].strip() for b in BAD_FILES])
def test_input_error_is_the_cli_message(stemdem, drop, tmp_path, old, new, key):
    text = drop.read_text()
    assert text.count(old) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(old, new))
    p = cli("run", bad, "--out", tmp_path / "out", "-q", check=False)
    assert p.returncode == 2
    assert p.stderr.startswith("error: ")
    expected = p.stderr[len("error: "):].rstrip("\n")
    with pytest.raises(stemdem.InputError) as e:
        stemdem.Scenario.from_file(str(bad))
    assert str(e.value) == expected
    m = re.match(r"(.*):(\d+):(\d+): key '([^']*)'", expected)
    assert m, expected
    assert e.value.file == m.group(1) == str(bad)
    assert e.value.line == int(m.group(2)) and e.value.column == int(m.group(3))
    assert e.value.key == m.group(4) == key
    # The same text with the file's name gives the same message; run() of the path too.
    with pytest.raises(stemdem.InputError) as e:
        stemdem.Scenario.from_toml(bad.read_text(), name=str(bad))
    assert str(e.value) == expected
    with pytest.raises(stemdem.InputError) as e:
        stemdem.run(str(bad))
    assert str(e.value) == expected
    assert isinstance(e.value, Exception)


# --- round trips and copies ------------------------------------------------------------------

def test_to_toml_round_trip(stemdem, drop):
    sc = stemdem.Scenario(drop)
    sc["bodies.impactor.drop_height"] = 0.5
    sc["simulation.stop_after_failure"] = 0.002
    text = sc.to_toml()
    t = tomllib.loads(text)  # valid TOML with the edited values
    assert next(b for b in t["bodies"] if b["name"] == "impactor")["drop_height"] == 0.5
    assert t["simulation"]["stop_after_failure"] == 0.002
    back = stemdem.Scenario.from_toml(text)
    assert back.to_dict() == sc.to_dict()
    assert back.to_toml() == text
    assert summary(stemdem, back) == summary(stemdem, sc)


def test_relative_paths_of_from_toml(stemdem, examples, tmp_path, monkeypatch):
    # The terrain grid "terrain.asc" of the file is relative: from the folder of `name`, else
    # from the current directory.
    path = examples / "rockfall" / "clump_on_terrain.toml"
    sc = stemdem.Scenario(path)
    text = path.read_text()
    assert 'grid = "terrain.asc"' in text
    assert stemdem.Scenario.from_toml(text, name=str(path)).info() == sc.info()
    assert stemdem.Scenario.from_toml(sc.to_toml(), name=str(path)).info() == sc.info()
    monkeypatch.chdir(path.parent)
    assert stemdem.Scenario.from_toml(text).info() == sc.info()
    monkeypatch.chdir(tmp_path)
    with pytest.raises(stemdem.InputError) as e:
        stemdem.Scenario.from_toml(text)
    assert "terrain.asc" in str(e.value)
    # A scenario read from its file keeps resolving from its folder wherever Python is.
    assert stemdem.Scenario(path).info() == sc.info()


def test_to_dict_from_dict_round_trip(stemdem, drop):
    sc = stemdem.Scenario(drop)
    sc["materials.fresh_spruce.modulus_of_rupture"] = 45e6
    d = sc.to_dict()
    back = stemdem.Scenario.from_dict(d)
    assert back.to_dict() == d
    assert back["materials.fresh_spruce.modulus_of_rupture"] == 45e6
    assert summary(stemdem, back) == summary(stemdem, sc)
    d["simulation"]["duration"] = 1.0  # the dict is a copy, not a view
    assert sc["simulation.duration"] == 0.03


def test_copy_is_independent(stemdem, drop):
    sc = stemdem.Scenario(drop)
    c = sc.copy()
    assert c.to_dict() == sc.to_dict() and c.name == sc.name
    c["simulation.duration"] = 0.01
    assert sc["simulation.duration"] == 0.03
    sc["bodies.impactor.mass"] = 10.0
    assert c["bodies.impactor.mass"] == 20.0
    assert stemdem.run(c).end_time < 0.011


# --- info() against the CLI's header ---------------------------------------------------------

HEADER = re.compile(r"(\d+) stem\(s\), (\d+) nodes, (\d+) bonds; dt = (\S+) s \(([^,]+), "
                    r"stability limit (\S+) s\); (\d+) steps planned")


def check_info(info, header_text):
    m = HEADER.search(header_text)
    assert m, header_text
    assert info["stems"] == int(m.group(1))
    assert info["nodes"] == int(m.group(2))
    assert info["bonds"] == int(m.group(3))
    assert f"{info['time_step']:.4g}" == m.group(4)
    assert f"{info['stability_limit']:.4g}" == m.group(6)
    assert info["steps"] == int(m.group(7))
    assert math.isclose(info["steps"] * info["time_step"], info["duration"], rel_tol=1e-3)


def test_info_is_the_cli_header(stemdem, drop, tmp_path):
    with open(drop, "rb") as f:
        t = tomllib.load(f)
    info = stemdem.Scenario(drop).info()
    p = cli("run", drop, "--out", tmp_path / "out")
    check_info(info, p.stdout)
    assert info["bodies"] == len(t["bodies"])
    assert info["duration"] == t["simulation"]["duration"]
    s = conftest.load_json(tmp_path / "out" / "summary.json")
    assert info["steps"] == s["steps"] and info["time_step"] == s["time_step"]["dt"]


def test_default_is_the_cli_default(stemdem, tmp_path):
    # `stemdem run` with no file: read its header, then stop it (SIGTERM: it saves and exits).
    p = subprocess.Popen([conftest._binary(), "run", "--out", str(tmp_path / "out")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = [p.stdout.readline(), p.stdout.readline()]
    finally:
        p.send_signal(signal.SIGTERM)
        p.communicate(timeout=60)
    sc = stemdem.Scenario.default()
    assert lines[0].startswith("stemdem ") and lines[0].rstrip().endswith(sc["scenario.name"])
    check_info(sc.info(), lines[1])
