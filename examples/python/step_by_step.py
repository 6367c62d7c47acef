#!/usr/bin/python3
"""A run step by step: the deflected shape of a stem in three-point bending, up to its failure.

Takes examples/three_point_bending.toml (an 8 cm fresh spruce stem on supports 1 m apart, its
mid-span node driven down at 40 mm/s, unloaded part-way once, then loaded to failure) as a
stemdem.Simulation and advances it in chunks of --chunk simulated seconds:

1. At each chunk it copies the stem's node positions (sim.positions is a view onto the C++ state,
   valid until the next step) and reads the mid-span deflection and the largest |M|/M_Rupt.
2. Before each chunk it takes a checkpoint. The first chunk that ends with a broken bond sends it
   back to the checkpoint before it, from which it steps in chunks of 1 ms to find the millisecond
   of the failure; restored once more and stepped to where the first pass stopped, it checks that
   the state is bit for bit the first pass's.
3. It runs on to the end and checks that the Result is the one stemdem.run gives.

Prints the numbers and plots the shapes (deflection [mm] against x [m]) and the probe's
load-deflection curve into --out (PNG, matplotlib's Agg backend).

Run from the repository root after the build (README: the two commands):
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/step_by_step.py [--out step_by_step.png]
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import stemdem

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "three_point_bending.toml")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default=SCENARIO)
    parser.add_argument("--chunk", type=float, default=0.05, help="simulated time per chunk [s]")
    parser.add_argument("--shapes", type=float, nargs="+", default=[0.1, 0.3, 0.45, 0.65],
                        help="times [s] of the shapes plotted (the nearest chunk's), besides the last intact one")
    parser.add_argument("--out", default="step_by_step.png")
    args = parser.parse_args()

    scenario = stemdem.Scenario(args.scenario)
    sim = stemdem.Simulation(scenario)
    stem = sim.stems[0]
    nodes = slice(stem["first_node"], stem["first_node"] + stem["node_count"])
    mid = stem["node_count"] // 2                    # the driven mid-span node
    bonds = slice(stem["first_bond"], stem["first_bond"] + stem["bond_count"])
    initial = np.array(sim.positions[nodes])         # a copy: the view changes with every step
    print(f"{sim.stems[0]['name']}: {stem['node_count']} nodes, dt = {sim.time_step:.4g} s, "
          f"{sim.steps_planned} steps planned to t = {sim.end_time:g} s")

    def deflection(positions):
        """Downward displacement of every node [m] (gravity is off: the stem starts straight)."""
        return -(positions[:, 2] - initial[:, 2])

    shapes = [(0.0, initial)]                        # (time [s], node positions (n, 3) [m])
    quarter = stem["node_count"] // 4
    print(f"{'t [s]':>8} {'mid-span [mm]':>14} {'quarter-span [mm]':>18} {'yielded':>8} {'broken':>7}")
    checkpoint = None
    while not sim.done:
        checkpoint = sim.checkpoint()                # before the chunk: kept if it breaks
        sim.run_until(sim.time + args.chunk)
        positions = np.array(sim.positions[nodes])
        states = sim.bond_states
        yielded = int(np.count_nonzero(states["yielded"][bonds]))
        broken = int(np.count_nonzero(states["broken"][bonds]))
        w = 1e3 * deflection(positions)
        print(f"{sim.time:8.4f} {w[mid]:14.3f} {w[quarter]:18.3f} {yielded:8d} {broken:7d}")
        if broken:
            break
        shapes.append((sim.time, positions))
    if not sim.bond_states["broken"][bonds].any():
        raise SystemExit(f"{args.scenario}: no bond broke by t = {sim.time:g} s")
    first_pass = (sim.step_count, np.array(sim.positions), np.array(sim.velocities))

    # Back to the checkpoint before the failure, and through the chunk again in 1 ms chunks.
    sim.restore(checkpoint)
    print(f"restored the checkpoint at t = {checkpoint.time:.4f} s (step {checkpoint.step}); "
          f"{len(bytes(checkpoint))} bytes")
    last_intact = None
    while not sim.bond_states["broken"][bonds].any():
        last_intact = (sim.time, np.array(sim.positions[nodes]))
        sim.run_until(sim.time + 1e-3)
    print(f"the first bond breaks between t = {last_intact[0]:.4f} s and {sim.time:.4f} s; "
          f"mid-span deflection then {1e3 * deflection(last_intact[1])[mid]:.3f} mm")

    # From the checkpoint again, straight to the step where the first pass stopped: the same state,
    # bit for bit.
    sim.restore(checkpoint)
    sim.step(first_pass[0] - checkpoint.step)
    same = (np.array_equal(sim.positions, first_pass[1])
            and np.array_equal(sim.velocities, first_pass[2]))
    print(f"replay after restore identical to the first pass at step {sim.step_count}: {same}")

    result = sim.run()
    direct = stemdem.run(scenario)                  # the whole run at once, as `stemdem run`
    wall = {"wall_time", "node_steps_per_second"}  # the only keys of summary.json that may differ
    identical = (all(result.summary[k] == direct.summary[k] for k in direct.summary.keys() - wall)
                 and all(np.array_equal(result.history[k], direct.history[k]) for k in direct.history))
    failure = result.failures[0]
    print(f"peak load {result.peak_load:.6g} N at deflection {1e3 * result.deflection_at_peak:.4g} mm; "
          f"elastic stiffness {result.elastic_stiffness / 1e3:.5g} N/mm; first yield at "
          f"{result.first_yield_load:.5g} N, t = {result.first_yield_time:.5g} s")
    print(f"failure: stem '{failure['stem']}' bond {failure['bond']} at t = {failure['time']:.6g} s; "
          f"run ended at t = {result.end_time:.6g} s after {result.steps} steps")
    print(f"Result of the stepped Simulation identical to stemdem.run: {identical}")

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    picked = [min(shapes, key=lambda s: abs(s[0] - t)) for t in args.shapes] + [last_intact]
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(picked)))
    for (t, positions), colour in zip(picked, colours):
        label = f"t = {t:.4f} s" + (", last before the failure" if t == last_intact[0] else "")
        left.plot(positions[:, 0], -1e3 * deflection(positions), marker=".", color=colour, label=label)
    left.set_xlabel("x [m]")
    left.set_ylabel("z - z0 [mm] (stem node positions)")
    left.set_title("deflected shape of the stem", fontsize=9)
    deepest = max(deflection(positions).max() for _, positions in picked)  # [m]
    left.set_ylim(-1.6e3 * deepest, 0.1e3 * deepest)  # room for the legend below the shapes
    left.legend(fontsize=7, loc="lower center", ncol=2)
    left.grid(alpha=0.3)
    right.plot(1e3 * result.history["deflection"], 1e-3 * result.history["load"], lw=0.8)
    right.plot(1e3 * result.deflection_at_peak, 1e-3 * result.peak_load, "o", label="peak")
    right.set_xlabel("mid-span deflection [mm]")
    right.set_ylabel("load [kN]")
    right.set_title("probe: load against deflection", fontsize=9)
    right.legend(fontsize=7)
    right.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
