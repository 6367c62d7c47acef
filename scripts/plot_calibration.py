#!/usr/bin/python3
"""The figure of a calibration: measured against calibrated curves.

Usage: plot_calibration.py DIR   (the --out folder of `stemdem calibrate`)

Reads DIR/calibration.json and DIR/fit_<experiment>.csv and writes DIR/calibration.png: one
panel per experiment (quasi-static: force against displacement; impact: force against time,
and the displacement against time when it was measured), the calibrated parameters in the
legend. Exit code 2 when matplotlib or the files are missing.
"""
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("error: matplotlib is missing: apt-get install python3-matplotlib (or scripts/setup.sh)",
          file=sys.stderr)
    sys.exit(2)


def read_fit(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.split(" [")[0] for h in rows[0]]
    columns = {h: [] for h in header}
    for row in rows[1:]:
        for h, v in zip(header, row):
            columns[h].append(float(v) if v != "" else math.nan)
    return columns


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = sys.argv[1]
    try:
        with open(os.path.join(folder, "calibration.json")) as f:
            report = json.load(f)
    except OSError as e:
        print(f"error: {e}: give the --out folder of stemdem calibrate", file=sys.stderr)
        return 2
    experiments = report["experiments"]
    panels = []
    for e in experiments:
        fit = read_fit(os.path.join(folder, e["fit_file"]))
        panels.append((e, fit, "force"))
        if e["kind"] == "impact" and not all(math.isnan(v) for v in fit["measured_displacement"]):
            panels.append((e, fit, "displacement"))
    columns = min(2, len(panels))
    rows = math.ceil(len(panels) / columns)
    # Constrained layout places the panels right under the title block, whatever its lines.
    fig, axes = plt.subplots(rows, columns, figsize=(7 * columns, 4.8 * rows), squeeze=False,
                             layout="constrained")
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax, (e, fit, what) in zip(axes.flat, panels):
        if e["kind"] == "quasi_static":
            x_measured = [1e3 * v for v in fit["measured_displacement"]]
            x_model = x_measured
            ax.set_xlabel("nose displacement [mm]")
        else:
            x_measured = [1e3 * v for v in fit["time"]]
            x_model = x_measured
            ax.set_xlabel("time since first contact [ms]")
        if what == "force":
            ax.plot(x_measured, [1e-3 * v for v in fit["measured_force"]], ".", ms=2.5, color="0.55",
                    label="measured")
            ax.plot(x_model, [1e-3 * v for v in fit["calibrated_force"]], "-", lw=1.6, color="C3",
                    label="calibrated model")
            ax.set_ylabel("force on the stem [kN]")
            quality = f"force NRMSE {e['force_nrmse']:.3f}"
            if e.get("measured_failure") and e.get("force_nrmse_before_failure") is not None:
                quality += f" ({e['force_nrmse_before_failure']:.3f} before the failure)"
            quality += f", peak {100 * e['peak_force_error']:+.1f} %"
        else:
            ax.plot(x_measured, [1e3 * v for v in fit["measured_displacement"]], ".", ms=2.5,
                    color="0.55", label="measured")
            ax.plot(x_model, [1e3 * v for v in fit["calibrated_displacement"]], "-", lw=1.6,
                    color="C0", label="calibrated model")
            ax.set_ylabel("impactor displacement [mm]")
            quality = f"displacement NRMSE {e['displacement_nrmse']:.3f}"
        kind = "quasi-static three-point bending" if e["kind"] == "quasi_static" else "drop-weight impact"
        ax.set_title(f"{e['name']} ({kind})\n{quality}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=9)
    p = report["parameters"]
    lines = []
    for name in report["fitted"]:
        q = p[name]
        se = q.get("standard_error")
        scale = q["display_value"] / q["value"] if q["value"] else 1.0
        err = f" ± {se * scale:.2g}" if se is not None else " (not determined)"
        lines.append(f"{q['symbol']} = {q['display_value']:.4g}{err} {q['display_unit'] if q['display_unit'] != '-' else ''}")
    rows_of_text = ["  ".join(lines[i:i + 3]) for i in range(0, len(lines), 3)]
    fig.suptitle("stemdem calibration\n" + "\n".join(rows_of_text), fontsize=9)
    out = os.path.join(folder, "calibration.png")
    fig.savefig(out, dpi=150)
    print(f"  wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
