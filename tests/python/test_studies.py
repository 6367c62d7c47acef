# stemdem.validate, calibrate and campaign (docs/python.md, "Studies"): each equals
# the CLI's output of the same command. Truth: `stemdem validate --json --group G`,
# calibration.json of `stemdem calibrate ... --fix`, campaign.json and results.csv of
# `stemdem campaign`. Only wall times and thread counts may differ.
#   validate groups: hertz, bounce, cyclic_bond (each < 0.2 s on this machine);
#   calibrate: 4 of the 5 quasi-static parameters fixed (MOR alone: 2 simulations, ~1 s);
#   campaign: examples/campaigns/drop_weight_breaking.toml (24 samples, ~1 s on 2 workers).

import csv
import json

import numpy as np
import pytest

from conftest import cli, load_json, read_csv

# calibration.json keys that measure the machine, not the calibration.
CALIBRATION_MACHINE_KEYS = ("wall_time", "threads")


@pytest.mark.parametrize("group", ["hertz", "bounce", "cyclic_bond"])
def test_validate_group_equals_cli(stemdem, group):
    expected = json.loads(cli("validate", "--json", "--group", group).stdout)
    got = stemdem.validate(group=group)
    assert isinstance(got, list) and len(got) == len(expected) >= 1
    assert got == expected
    for case in got:
        assert set(case) >= {"name", "model", "reference", "rel_error", "tolerance", "passed",
                             "unit", "note"}


FIX = {"youngs_modulus": 12e9, "elastic_limit": 30e6, "alpha_nl": 0.25, "alpha_unld": 1.3}


def _fix_args(fix):
    args = []
    for k, v in fix.items():
        args += ["--fix", f"{k}={v!r}"]
    return args


OPTIONS = [({}, []), ({"segments": 20, "threads": 1}, ["--segments", "20", "--threads", "1"])]


@pytest.mark.parametrize("options,args", OPTIONS, ids=["defaults", "segments_20_threads_1"])
def test_calibrate_equals_cli(stemdem, examples, tmp_path, options, args):
    experiment = str(examples / "calibration" / "spruce_three_point.toml")
    cli("calibrate", experiment, "--out", tmp_path / "cli", "--quiet", *_fix_args(FIX), *args)
    expected = load_json(tmp_path / "cli" / "calibration.json")
    calls = []
    got = stemdem.calibrate([experiment], fix=FIX, **options,
                            progress=lambda evaluations, best: calls.append((evaluations, best)))
    strip = lambda d: {k: v for k, v in d.items() if k not in CALIBRATION_MACHINE_KEYS}
    assert strip(got) == strip(expected)
    assert got["fitted"] == ["modulus_of_rupture"]
    # docs/calibration.md: about span / 25 segments by default, 30 for this 1.2 m stem.
    assert got["experiments"][0]["segments"] == options.get("segments", 30)
    for name, value in FIX.items():
        assert got["parameters"][name]["value"] == value
        assert got["parameters"][name]["fitted"] is False
    evaluations = [c[0] for c in calls]
    assert evaluations == sorted(evaluations) and all(isinstance(e, int) for e in evaluations)
    assert all(e <= got["simulations"] for e in evaluations)


def test_calibrate_with_out_writes_the_cli_files(stemdem, examples, tmp_path):
    experiment = str(examples / "calibration" / "spruce_three_point.toml")
    cli("calibrate", experiment, "--out", tmp_path / "cli", "--quiet", *_fix_args(FIX))
    got = stemdem.calibrate([experiment], out=str(tmp_path / "py"), fix=FIX)
    on_disk = load_json(tmp_path / "py" / "calibration.json")
    strip = lambda d: {k: v for k, v in d.items() if k not in CALIBRATION_MACHINE_KEYS}
    assert strip(on_disk) == strip(got)
    for name in ("fit_spruce_three_point.csv", "calibrated_spruce_three_point.toml"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert not (tmp_path / "py" / "calibration.png").exists()  # the figure is not drawn


def _raw_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_campaign_equals_cli(stemdem, examples, tmp_path):
    campaign = str(examples / "campaigns" / "drop_weight_breaking.toml")
    cli("campaign", campaign, "--out", tmp_path / "cli", "--jobs", "2")
    r = stemdem.campaign(campaign, str(tmp_path / "py"), jobs=2)
    expected = load_json(tmp_path / "cli" / "campaign.json")
    assert r.summary == expected
    assert r.out == str(tmp_path / "py")
    # counts: the CLI's "N recorded before, M run now; K of N recorded, k ok, f failed".
    for k in ("recorded", "ok", "failed"):
        assert r.counts[k] == expected["counts"][k], k
    assert load_json(tmp_path / "py" / "campaign.json") == expected
    assert (tmp_path / "py" / "results.csv").read_bytes() == \
        (tmp_path / "cli" / "results.csv").read_bytes()
    # results: the columns of results.csv, numbers float64 and words str.
    header, rows = _raw_csv(tmp_path / "cli" / "results.csv")
    assert list(r.results) == header
    numbers = read_csv(tmp_path / "cli" / "results.csv")
    for k, name in enumerate(header):
        got = np.asarray(r.results[name])
        assert got.shape == (len(rows),), name
        texts = [row[k] for row in rows]
        if got.dtype.kind in "US":
            assert got.tolist() == texts, name
        else:
            assert got.dtype == np.float64, name
            assert np.array_equal(got, numbers[name], equal_nan=True), name
    assert r.results["failure"].dtype.kind in "US"
    assert set(r.results["failure"].tolist()) == {"broken", "intact"}
    assert r.results["peak_load"].dtype == np.float64


def test_campaign_shard(stemdem, examples, tmp_path):
    # --shard I/N runs the samples with index mod N = I - 1 into OUT/shard-I-of-N/.
    campaign = str(examples / "campaigns" / "drop_weight_breaking.toml")
    cli("campaign", campaign, "--out", tmp_path / "cli", "--jobs", "1", "--shard", "1/3")
    try:
        r = stemdem.campaign(campaign, str(tmp_path / "py"), jobs=1, shard="1/3")
    except TypeError:  # docs/python.md does not say how a shard is spelt: "I/N" or (I, N)
        r = stemdem.campaign(campaign, str(tmp_path / "py"), jobs=1, shard=(1, 3))
    cli_shard, py_shard = tmp_path / "cli" / "shard-1-of-3", tmp_path / "py" / "shard-1-of-3"
    assert r.summary == load_json(cli_shard / "campaign.json")
    assert (py_shard / "results.csv").read_bytes() == (cli_shard / "results.csv").read_bytes()
    assert list(r.results["index"]) == [0.0, 3.0, 6.0, 9.0, 12.0, 15.0, 18.0, 21.0]
