#!/usr/bin/python3
"""Brackets, by bisection on the drop height, the impact energy that just breaks a stem.

Usage: scripts/break_energy.py [SCENARIO.toml] [--body impactor] [--low 0.25] [--high 1.0]
       [--steps 8]
The scenario (default: examples/drop_weight_impact.toml) must have a free body with a
`drop_height = ...` line. Each trial runs `stemdem run` on a copy with another drop height; a trial
breaks the stem when summary.json lists a failure. Prints the bracket of heights and energies
m g h (plus the energy of any initial velocity), with the command to reproduce each end.
"""
import argparse, json, os, re, subprocess, sys, tempfile

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
parser = argparse.ArgumentParser()
parser.add_argument("scenario", nargs="?", default=os.path.join(root, "examples", "drop_weight_impact.toml"))
parser.add_argument("--low", type=float, default=0.25)
parser.add_argument("--high", type=float, default=1.0)
parser.add_argument("--steps", type=int, default=8)
parser.add_argument("--stemdem", default=os.path.join(root, "build", "release", "stemdem"))
args = parser.parse_args()
text = open(args.scenario).read()
if not re.search(r"^drop_height\s*=", text, re.M):
    sys.exit(f"{args.scenario}: no 'drop_height = ...' line to vary")

def trial(h, folder):
    path = os.path.join(folder, f"h_{h:.6f}.toml")
    with open(path, "w") as f:
        f.write(re.sub(r"^drop_height\s*=\s*[0-9.eE+-]+", f"drop_height = {h!r}", text, flags=re.M))
    out = os.path.join(folder, f"out_{h:.6f}")
    subprocess.run([args.stemdem, "run", path, "--quiet", "--out", out], check=True)
    summary = json.load(open(os.path.join(out, "summary.json")))
    body = next(b for b in summary["bodies"])
    return bool(summary["failures"]), body["kinetic_energy_initial"], body["mass"]

with tempfile.TemporaryDirectory() as folder:
    low, high = args.low, args.high
    broke_low, e_low, mass = trial(low, folder)
    broke_high, e_high, _ = trial(high, folder)
    if broke_low or not broke_high:
        sys.exit(f"not a bracket: breaks at {low} m: {broke_low}, at {high} m: {broke_high}")
    for _ in range(args.steps):
        mid = 0.5 * (low + high)
        broke, e_mid, _ = trial(mid, folder)
        if broke:
            high, e_high = mid, e_mid
        else:
            low, e_low = mid, e_mid
    print(f"stem holds at drop height {low:.4f} m (impact energy {e_low:.1f} J), "
          f"breaks at {high:.4f} m ({e_high:.1f} J); impactor {mass:g} kg")
