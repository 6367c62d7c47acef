#!/usr/bin/python3
"""Runs every example and compares the SHA-256 of each output file with tests/output_hashes.txt.

A refactor must leave every example's outputs the same bytes: summary.json, every CSV, every
ParaView file, calibration.json, the calibrated scenarios and what the command prints. What
changes from run to run by nature is taken out before hashing: wall times and rates, host, git
revision, start and end times, the command line (JSON keys below; the 'ran ... in X s' line of
the printed summary), the paths of the scenario and its grid in generated_scenario.toml (they
depend on where the checkout is). Figures (PNG) are not hashed.

    scripts/output_hashes.py STEMDEM [--update] [--only NAME...] [--skip-calibration]

Exit codes: 0 all equal, 1 a difference (each file named), 2 bad use. --update rewrites the
stored list: do that only on purpose, when an issue asks for changed outputs, and say so in the
commit.
"""
import argparse
import hashlib
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "tests" / "output_hashes.txt"

# JSON keys whose values differ between identical runs (times, host, revision, command line).
VOLATILE_KEYS = {
    "wall_time", "wall_seconds", "node_steps_per_second", "git_revision", "host", "start_time",
    "end_time_utc", "command_line", "simulations_per_second",
}
# manifest.json: its times are wall-clock dates.
MANIFEST_VOLATILE = VOLATILE_KEYS | {"end_time"}


def strip_keys(value, keys):
    if isinstance(value, dict):
        return {k: strip_keys(v, keys) for k, v in value.items() if k not in keys}
    if isinstance(value, list):
        return [strip_keys(v, keys) for v in value]
    return value


def normalised(path: pathlib.Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".json":
        keys = MANIFEST_VOLATILE if path.name == "manifest.json" else VOLATILE_KEYS
        return json.dumps(strip_keys(json.loads(data), keys), sort_keys=True, indent=1).encode()
    if path.name == "generated_scenario.toml":
        # Where the scenario and its terrain grid were, as seen from the run folder: the checkout's.
        text = data.decode()
        text = re.sub(r"(?m)^# \S+\.toml:$", "# <scenario>:", text)
        text = re.sub(r'(?m)^grid = ".*"', 'grid = "<grid>"', text)
        return text.encode()
    return data


def normalised_stdout(text: str, out_dir: pathlib.Path) -> bytes:
    text = text.replace(str(out_dir), "<out>")
    # "ran 12731 steps to t = 0.03 s in 0.11 s (1.2e+06 node-steps/s)": the wall part varies.
    text = re.sub(r" in [0-9.]+ s \([^)]*steps/s\)", " in <wall>", text)
    # "settled for 1 s before t = 0 (55302 steps, damping 0.8, 1.01 s wall)"
    text = re.sub(r", [0-9.]+ s wall\)", ", <wall>)", text)
    # calibrate: "195 simulations on 2 thread(s) in 49.1 s"
    text = re.sub(r" on \d+ thread\(s\) in [0-9.]+ s", " on <threads> in <wall>", text)
    return text.encode()


def cases(skip_calibration: bool):
    """(name, command arguments after the binary) of every example."""
    # Paths relative to the checkout (the commands run in it): the outputs name the scenario or
    # experiment file, and must be the same bytes in any clone.
    out = [("default", ["run"])]
    for f in sorted((ROOT / "examples").glob("*.toml")):
        out.append((f.stem, ["run", f.relative_to(ROOT).as_posix()]))
    for f in sorted((ROOT / "examples" / "rockfall").glob("*.toml")):
        out.append((f"rockfall/{f.stem}", ["run", f.relative_to(ROOT).as_posix()]))
    if not skip_calibration:
        for f in sorted((ROOT / "examples" / "calibration").glob("*.toml")):
            out.append((f"calibration/{f.stem}", ["calibrate", f.relative_to(ROOT).as_posix()]))
    return out


def hash_case(binary: str, name: str, args, work: pathlib.Path):
    """{relative file: sha256} of one example's outputs, 'stdout' included."""
    out_dir = work / name.replace("/", "_")
    proc = subprocess.run([binary, *args, "--out", str(out_dir)], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "2"})
    if proc.returncode != 0:
        raise RuntimeError(f"{name}: exit {proc.returncode}\n{proc.stderr}")
    hashes = {"stdout": hashlib.sha256(normalised_stdout(proc.stdout, out_dir)).hexdigest()}
    for f in sorted(out_dir.rglob("*")):
        if f.is_file() and f.suffix != ".png":
            rel = f.relative_to(out_dir).as_posix()
            hashes[rel] = hashlib.sha256(normalised(f)).hexdigest()
    return hashes


def read_stored():
    stored = {}
    if STORED.exists():
        for line in STORED.read_text().splitlines():
            if line and not line.startswith("#"):
                key, digest = line.rsplit(" ", 1)
                stored[key] = digest
    return stored


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("binary")
    ap.add_argument("--update", action="store_true", help="rewrite tests/output_hashes.txt")
    ap.add_argument("--only", nargs="*", help="example names (default: all)")
    ap.add_argument("--skip-calibration", action="store_true")
    a = ap.parse_args()
    todo = [c for c in cases(a.skip_calibration) if not a.only or c[0] in a.only]
    if not todo:
        print("output_hashes: no example matches --only", file=sys.stderr)
        return 2
    stored = read_stored()
    found = {}
    with tempfile.TemporaryDirectory(prefix="stemdem-hashes-") as tmp:
        for name, args in todo:
            for rel, digest in hash_case(a.binary, name, args, pathlib.Path(tmp)).items():
                found[f"{name}/{rel}"] = digest
    if a.update:
        kept = {k: v for k, v in stored.items() if not any(k.startswith(n + "/") for n, _ in todo)}
        kept.update(found)
        STORED.write_text("# SHA-256 of every example's outputs (scripts/output_hashes.py --update)\n" +
                          "".join(f"{k} {v}\n" for k, v in sorted(kept.items())))
        print(f"output_hashes: wrote {len(found)} hashes of {len(todo)} examples to {STORED}")
        return 0
    differ = []
    for key in sorted(set(found) | {k for k in stored if any(k.startswith(n + "/") for n, _ in todo)}):
        if key not in stored:
            differ.append(f"  new file (not in the stored list): {key}")
        elif key not in found:
            differ.append(f"  missing file (in the stored list, not written): {key}")
        elif stored[key] != found[key]:
            differ.append(f"  different bytes: {key}")
    if differ:
        print(f"output_hashes: {len(differ)} of {len(found)} outputs differ from {STORED.name}:")
        print("\n".join(differ))
        return 1
    print(f"output_hashes: all {len(found)} outputs of {len(todo)} examples are the stored bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
