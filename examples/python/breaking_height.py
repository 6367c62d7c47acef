#!/usr/bin/python3
"""The drop height that breaks the stem, against its modulus of rupture (MOR).

Starts from examples/drop_weight_break.toml (a 20 kg guided drop weight on an 8 cm fresh spruce
stem resting on two supports 1 m apart). For each MOR it bisects the weight's drop height
(`bodies.impactor.drop_height` [m]) between a height at which the stem holds and one at which it
breaks (`Result.broken`: a bond failed), until the bracket is narrower than --tol. The impact
energy is m g h (the weight starts 0.1 mm above the stem).

With the elastic limit a fixed fraction of MOR (elastic_limit_ratio) and stiffnesses that do not
depend on it, every energy of the trilinear bending law (docs/model.md section 3) scales with
M_Rupt^2 in a quasi-static test: moments with MOR, rotations with M / k. The plot draws that
h ~ MOR^2 through the file's MOR (dashed) to show how far the impact departs from it.

Each MOR's bisection runs in its own worker of a ThreadPoolExecutor: stemdem.run releases the GIL,
so the workers run on separate cores. Prints a table and plots the breaking height against MOR
into --out (PNG, matplotlib's Agg backend).

The CLI's scripts/break_energy.py does the same bisection with `stemdem run` at the file's MOR
(51 MPa); docs/model.md section 8 discusses that height against the quasi-static work to failure.

Run from the repository root after the build (README: the two commands):
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/breaking_height.py
    ... --mor 35 43 51 59 67 --tol 0.01 --workers 2 --out breaking_height.png
"""
import argparse
import os
import time
from concurrent.futures import ThreadPoolExecutor

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import stemdem

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "drop_weight_break.toml")
MOR = "materials.fresh_spruce.modulus_of_rupture"  # [Pa]
HEIGHT = "bodies.impactor.drop_height"              # [m]
GRAVITY = 9.81                                      # [m/s^2], as in the scenario


def breaks(base, mor, height):
    """One run: does the stem break at this MOR [Pa] and drop height [m]?"""
    scenario = base.copy()  # each thread its own copy: a Scenario is not shared while it changes
    scenario[MOR] = mor
    scenario[HEIGHT] = height
    return stemdem.run(scenario).broken


def bisect(base, mor, low, high, tol):
    """The bracket (holds at, breaks at) [m] of the breaking height at this MOR, and the runs."""
    runs = 2
    while breaks(base, mor, low):      # widen the bracket until its ends differ
        low, high, runs = low / 2, low, runs + 1
    while not breaks(base, mor, high):
        low, high, runs = high, high * 2, runs + 1
    while high - low > tol:
        mid = 0.5 * (low + high)
        runs += 1
        if breaks(base, mor, mid):
            high = mid
        else:
            low = mid
    return low, high, runs


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default=SCENARIO)
    parser.add_argument("--mor", type=float, nargs="+", default=[35, 43, 51, 59, 67],
                        help="moduli of rupture [MPa]")
    parser.add_argument("--low", type=float, default=0.1, help="first lower height [m]")
    parser.add_argument("--high", type=float, default=2.0, help="first upper height [m]")
    parser.add_argument("--tol", type=float, default=0.01, help="bracket width to reach [m]")
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--out", default="breaking_height.png")
    args = parser.parse_args()

    base = stemdem.Scenario(args.scenario)
    mass = base["bodies.impactor.mass"]  # [kg]
    file_mor = base[MOR]
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        futures = [pool.submit(bisect, base.copy(), m * 1e6, args.low, args.high, args.tol)
                   for m in args.mor]
        brackets = [f.result() for f in futures]
    wall = time.perf_counter() - start

    print(f"{os.path.relpath(args.scenario)}: {mass:g} kg drop weight, MOR of the file "
          f"{file_mor / 1e6:g} MPa")
    print(f"{'MOR [MPa]':>10} {'holds at [m]':>13} {'breaks at [m]':>14} {'energy [J]':>11} {'runs':>5}")
    for m, (low, high, runs) in zip(args.mor, brackets):
        energy = mass * GRAVITY * 0.5 * (low + high)
        print(f"{m:10.1f} {low:13.4f} {high:14.4f} {energy:11.1f} {runs:5d}")
    total = sum(b[2] for b in brackets)
    print(f"{total} runs on {args.workers} worker(s) in {wall:.1f} s")

    heights = [0.5 * (b[0] + b[1]) for b in brackets]
    errors = [0.5 * (b[1] - b[0]) for b in brackets]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(args.mor, heights, yerr=errors, marker="o", capsize=3, label="bisection: the bracket")
    ax.axvline(file_mor / 1e6, color="grey", linestyle=":", label="MOR of the file")
    if file_mor / 1e6 in args.mor:
        h_file = heights[args.mor.index(file_mor / 1e6)]
        mors = [min(args.mor) + (max(args.mor) - min(args.mor)) * i / 50 for i in range(51)]
        ax.plot(mors, [h_file * (m * 1e6 / file_mor) ** 2 for m in mors], "--", color="grey",
                label="h ~ MOR$^2$ through the file's MOR")
    ax.set_xlabel("modulus of rupture [MPa]")
    ax.set_ylabel("breaking drop height [m]")
    ax.set_title(base["scenario.name"] if "scenario.name" in base else base.name, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
