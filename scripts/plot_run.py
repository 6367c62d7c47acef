#!/usr/bin/python3
"""Figures of a stemdem run folder, or of a campaign folder, as PNG files in DIR/figures/.

Usage: /usr/bin/python3 scripts/plot_run.py DIR     (or: stemdem plot DIR)

Reads DIR/history.csv (header cells "name [unit]"), DIR/summary.json, DIR/bonds.csv,
DIR/bond_history.csv, DIR/shape_at_peak.csv and DIR/trajectory.csv, all written by `stemdem run --out DIR`, and draws:

  load_deflection.png       load [kN] against deflection [mm] of the probe (quasi-static curve)
  load_deflection_time.png  load and deflection against time (two axes)
  energy_budget.png         where the work went, against time (stacked areas; work input as a line)
  moment_rotation.png       bending moment against bending rotation of the most loaded bond
  shape_at_peak.png         the stem's deformed shape at the peak load
  trajectory.png            every rock's path over the slope profile (height of the centre and of
                            the ground under it against the horizontal distance travelled), and
                            its speed (from DIR/trajectory.csv); with a verdict, the
                            structure's downhill line and each rock's verdict
  stem_energy.png           the energy the rocks lost to each stem and where it went in it: a bar
                            per stem, stacked elastic at its peak, plastic, damping, fracture,
                            with the energy taken as a marker (from summary.json "stems", in runs
                            with a rock and stems)

A campaign folder (DIR/results.csv and DIR/campaign.json, written by the campaign of many runs)
gets instead:

  probability.png           for each entry of campaign.json "probabilities": the probability of
                            each class of the output (the class "stopped" alone where there is
                            one) against the bin centres of the binned input, with the Wilson 95 %
                            intervals of campaign.json as error bars; one panel per entry
  scatter_<output>.png      for each numeric output: the output against each numeric input, one
                            panel per input (rows of results.csv whose status is not "ok" left
                            out; Spearman's rho of campaign.json "sensitivity" in the panel title)

A figure whose data the run does not have (no probe: no load curves) is skipped with a note.
Exit codes: 0 success, 2 bad input (no history.csv, nor results.csv and campaign.json, in DIR, or
matplotlib missing), 1 other errors.
Needs Debian's python3-matplotlib (scripts/setup.sh installs it).
"""

import csv
import json
import math
import os
import sys

FIGSIZE = (8, 5)  # [in]
DPI = 150


def fail(message, code=2):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(code)


try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    fail("matplotlib is not installed for /usr/bin/python3: install Debian's python3-matplotlib "
         "(apt-get install python3-matplotlib, or bash scripts/setup.sh)")


# --- Reading the run folder ----------------------------------------------------------------------


def split_header(cell):
    """'load [N]' -> ('load', 'N'); 'stem' -> ('stem', '')."""
    cell = cell.strip()
    if cell.endswith("]") and " [" in cell:
        name, unit = cell[:-1].rsplit(" [", 1)
        return name, unit
    return cell, ""


def read_table(path):
    """A CSV file as (columns: name -> list of values, units: name -> unit, names in order).
    Numbers become floats; other cells stay strings."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}, {}, []
    header = [split_header(c) for c in rows[0]]
    names = [n for n, _ in header]
    columns = {n: [] for n in names}
    for row in rows[1:]:
        for (name, _), cell in zip(header, row):
            try:
                columns[name].append(float(cell))
            except ValueError:
                columns[name].append(cell)
    return columns, {n: u for n, u in header}, names


def read_optional_table(path):
    return read_table(path) if os.path.isfile(path) else None


def read_json(path):
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        return json.load(f)


def column_sum(history, names):
    """Sum of the columns present (absent ones count as zero: older runs, no bodies)."""
    rows = len(history["time"])
    total = [0.0] * rows
    for name in names:
        for i, v in enumerate(history.get(name, [])):
            total[i] += v
    return total


def interpolate(xs, ys, x):
    """ys at x, linear between samples (xs increasing)."""
    if not xs:
        return float("nan")
    if x <= xs[0]:
        return ys[0]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if xs[i] > xs[i - 1] else 0.0
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


# --- Figures -------------------------------------------------------------------------------------


def new_figure():
    fig, ax = plt.subplots(figsize=FIGSIZE)
    ax.grid(True, alpha=0.3)
    return fig, ax


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    tmp = f"{path}.tmp.{os.getpid()}.png"
    fig.tight_layout()
    fig.savefig(tmp, dpi=DPI)
    plt.close(fig)
    os.replace(tmp, path)
    written.append(path)


def run_title(summary, what):
    name = summary.get("inputs", {}).get("name", "")
    return f"{what}\n{name}" if name else what


def first_failure(summary):
    failures = summary.get("failures", [])
    return failures[0] if failures else None


def load_limits(history, summary):
    """[kN] y-range of the load: up to the first failure (the dynamic ring-down after it would
    dwarf the curve), with a margin."""
    failure = first_failure(summary)
    t_end = failure["time"] if failure else math.inf
    loads = [v / 1e3 for t, v in zip(history["time"], history["load"]) if t <= t_end]
    lo, hi = min(0.0, min(loads)), max(0.0, max(loads))
    pad = 0.08 * (hi - lo if hi > lo else 1.0)
    return lo - pad, hi + pad


def plot_load_deflection(history, summary, out_dir, written):
    load = [v / 1e3 for v in history["load"]]               # [kN]
    deflection = [v * 1e3 for v in history["deflection"]]   # [mm]
    time = history["time"]
    fig, ax = new_figure()
    ax.plot(deflection, load, color="tab:blue", lw=1.6, label="probe load")
    peak = summary.get("peak_load", 0.0)
    if peak > 0:
        ax.plot(summary.get("deflection_at_peak", 0.0) * 1e3, peak / 1e3, "o", color="tab:red",
                ms=13, mfc="none", mew=2, label=f"peak {peak / 1e3:.3g} kN", zorder=4)
    yield_info = summary.get("first_yield", {})
    if yield_info.get("time", -1.0) >= 0:
        t = yield_info["time"]
        ax.plot(interpolate(time, deflection, t), yield_info.get("load", 0.0) / 1e3, "s",
                color="tab:orange", ms=7,
                label=f"first yield {yield_info.get('load', 0.0) / 1e3:.3g} kN")
    failure = first_failure(summary)
    if failure:
        t = failure["time"]
        ax.plot(interpolate(time, deflection, t), interpolate(time, load, t), "X", color="black",
                ms=9, label=f"failure at t = {t:.4g} s")
    stiffness = summary.get("elastic_stiffness", 0.0)
    if stiffness > 0 and peak > 0:
        d = peak / stiffness * 1e3  # [mm] where the elastic line reaches the peak load
        ax.plot([0, d], [0, peak / 1e3], "--", color="gray", lw=1,
                label=f"elastic stiffness {stiffness / 1e6:.4g} kN/mm")
    ax.set_xlabel("deflection [mm]")
    ax.set_ylabel("load [kN]")
    ax.set_title(run_title(summary, "Load against deflection"))
    # The loaded part: a drop weight's free flight before and after the contact is left out.
    largest = max(abs(v) for v in load)
    loaded = [d for d, l in zip(deflection, load) if abs(l) > 0.01 * largest] or deflection
    lo, hi = min(0.0, min(loaded)), max(0.0, max(loaded))
    pad = 0.04 * (hi - lo if hi > lo else 1.0)
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_ylim(*load_limits(history, summary))
    ax.legend(loc="upper left")
    save(fig, out_dir, "load_deflection.png", written)


def plot_load_deflection_time(history, summary, out_dir, written):
    time = history["time"]
    fig, ax = new_figure()
    ax.plot(time, [v / 1e3 for v in history["load"]], color="tab:blue", lw=1.6, label="load")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("load [kN]", color="tab:blue")
    ax.tick_params(axis="y", labelcolor="tab:blue")
    right = ax.twinx()
    right.plot(time, [v * 1e3 for v in history["deflection"]], color="tab:green", lw=1.6,
               label="deflection")
    right.set_ylabel("deflection [mm]", color="tab:green")
    # Both axes with their zero at the same height (the larger of the two fractions below zero).
    lo, hi = load_limits(history, summary)
    d = [v * 1e3 for v in history["deflection"]]
    d_lo, d_hi = 1.08 * min(0.0, min(d)), 1.08 * max(0.0, max(d))
    if hi > 0 and d_hi > 0:
        f = max(-lo / (hi - lo), -d_lo / (d_hi - d_lo))
        lo, d_lo = -f / (1 - f) * hi, -f / (1 - f) * d_hi
    ax.set_ylim(lo, hi)
    if d_hi > d_lo:
        right.set_ylim(d_lo, d_hi)
    right.tick_params(axis="y", labelcolor="tab:green")
    handles = ax.get_lines() + right.get_lines()
    failure = first_failure(summary)
    if failure:
        handles.append(ax.axvline(failure["time"], color="black", ls=":", lw=1.2,
                                  label=f"failure at t = {failure['time']:.4g} s"))
    ax.legend(handles, [h.get_label() for h in handles], loc="best")
    ax.set_title(run_title(summary, "Load and deflection against time"))
    save(fig, out_dir, "load_deflection_time.png", written)


# The energy terms of history.csv are its columns energy_<term> (the ledger's table,
# src/physics/energy_terms.hpp), grouped here by what their names say they are, so that a new term
# shows up without a change here: work_* is input, kinetic/elastic is stored, the rest dissipated.
ENERGY_GROUPS = [  # (label, colour, does a term name belong to it)
    ("stored (kinetic + elastic)", "tab:blue", lambda t: "kinetic" in t or "elastic" in t),
    ("plastic work", "tab:orange", lambda t: t == "plastic_work"),
    ("damping", "tab:green", lambda t: "damping" in t),
    ("released at failure", "tab:red", lambda t: "fracture" in t),
    ("contact plasticity and friction", "tab:purple", lambda t: True),
]


def energy_terms(history):
    """The ledger's term names in history.csv (energy_balance_error is no term)."""
    return [n[len("energy_"):] for n in history if n.startswith("energy_") and n != "energy_balance_error"]


def plot_energy(history, summary, out_dir, written):
    time = history["time"]
    terms = energy_terms(history)
    inputs = [t for t in terms if t.startswith("work_")]
    grouped = {label: [] for label, _, _ in ENERGY_GROUPS}
    for t in terms:
        if t in inputs:
            continue
        label = next(label for label, _, belongs in ENERGY_GROUPS if belongs(t))
        grouped[label].append("energy_" + t)
    layers = [(label, column_sum(history, grouped[label]), colour) for label, colour, _ in ENERGY_GROUPS]
    # Leave out terms that stay zero (no contacts, no failure...), keep the first four's order.
    layers = [l for i, l in enumerate(layers) if i < 4 or any(abs(v) > 0 for v in l[1])]
    initial = summary.get("energy", {}).get("initial", 0.0)
    work_in = column_sum(history, ["energy_" + t for t in inputs])
    work_line = [w + initial for w in work_in]
    fig, ax = new_figure()
    ax.stackplot(time, *[l[1] for l in layers], labels=[l[0] for l in layers],
                 colors=[l[2] for l in layers], alpha=0.75)
    ax.plot(time, work_line, color="black", lw=1.6,
            label="work input" + (" + initial energy" if abs(initial) > 1e-3 * max(
                [1.0] + [abs(w) for w in work_in]) else ""))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [J]")
    ax.set_xlim(time[0], time[-1])
    top = max(max(work_line), max(sum(l[1][i] for l in layers) for i in range(len(time))))
    ax.set_ylim(min(0.0, min(work_line)), 1.3 * top if top > 0 else 1.0)  # room for the legend
    ax.set_title(run_title(summary, "Energy budget"))
    ax.legend(loc="upper center", ncol=3, fontsize="small", framealpha=0.9)
    save(fig, out_dir, "energy_budget.png", written)


def most_loaded_bond(bond_history, bonds):
    """The bond of bond_history to show: a broken one if any, else the one of largest |M|/M_Rupt."""
    ids = [int(n[2:]) for n in bond_history if n.startswith("M_")]
    best, best_key = None, None
    for k in ids:
        m_rupt = bonds["m_rupt"][k] if bonds and k < len(bonds["m_rupt"]) else 1.0
        broken = bonds["broken"][k] if bonds and k < len(bonds["broken"]) else 0.0
        key = (broken, max(bond_history[f"M_{k}"]) / m_rupt)
        if best_key is None or key > best_key:
            best, best_key = k, key
    return best


def plot_moment_rotation(bond_history, bonds, summary, out_dir, written):
    k = most_loaded_bond(bond_history, bonds)
    if k is None:
        return "no bonds in bond_history.csv"
    theta = [v * 1e3 for v in bond_history[f"theta_{k}"]]  # [mrad]
    moment = [v / 1e3 for v in bond_history[f"M_{k}"]]     # [kN m]
    fig, ax = new_figure()
    ax.plot(theta, moment, color="tab:blue", lw=1.6, label="bending moment |M|")
    label = f"bond {k}"
    if bonds and k < len(bonds["m_rupt"]):
        label = f"stem '{bonds['stem'][k]}', bond {int(bonds['bond'][k])}"
        ax.axhline(bonds["m_elast"][k] / 1e3, color="tab:orange", ls="--", lw=1,
                   label=f"M_Elast = {bonds['m_elast'][k] / 1e3:.3g} kN·m")
        ax.axhline(bonds["m_rupt"][k] / 1e3, color="tab:red", ls="--", lw=1,
                   label=f"M_Rupt = {bonds['m_rupt'][k] / 1e3:.3g} kN·m")
        if bonds["broken"][k]:
            t = bonds["broken_time"][k]
            times = bond_history["time"]
            before = max((i for i, tt in enumerate(times) if tt < t), default=0)
            ax.plot(theta[before], moment[before], "X", color="black", ms=9,
                    label=f"failure at t = {t:.4g} s")
    ax.set_xlabel("bending rotation |θ| [mrad]")
    ax.set_ylabel("bending moment |M| [kN·m]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set_title(run_title(summary, f"Moment–rotation path of the most loaded bond ({label})"))
    ax.legend(loc="lower right")
    save(fig, out_dir, "moment_rotation.png", written)
    return None


def plot_shape(shape, summary, out_dir, written):
    comps = ["x", "y", "z"]
    x0 = {c: shape[f"{c}0"] for c in comps}
    x = {c: shape[c] for c in comps}
    n = len(shape["node"])
    # Along the stems: the axis of largest extent; across: the largest displacement component.
    extent = {c: max(x0[c]) - min(x0[c]) for c in comps}
    along = max(comps, key=lambda c: extent[c])
    disp = {c: [x[c][i] - x0[c][i] for i in range(n)] for c in comps}
    across = max((c for c in comps if c != along), key=lambda c: max(abs(v) for v in disp[c]))
    fig, ax = new_figure()
    stems = []
    for s in shape["stem"]:
        if s not in stems:
            stems.append(s)
    for i, s in enumerate(stems):
        idx = [j for j in range(n) if shape["stem"][j] == s]
        tag = f" '{s}'" if len(stems) > 1 else ""
        ax.plot([x0[along][j] for j in idx], [x0[across][j] * 1e3 for j in idx], "--",
                color="gray", lw=1.2, label="undeformed" + tag)
        ax.plot([x[along][j] for j in idx], [x[across][j] * 1e3 for j in idx], "o-",
                color=f"C{i}", lw=1.8, ms=4, label="at peak load" + tag)
    # Supports and drives, from the resolved inputs.
    node_rows = {(shape["stem"][j], int(shape["node"][j])): j for j in range(n)}
    marked = set()
    for c in summary.get("inputs", {}).get("constraints", []):
        stem, _, local = c.get("node", "").rpartition(":")
        j = node_rows.get((stem, int(local))) if local.lstrip("-").isdigit() else None
        if j is None:
            continue
        kind = "driven node" if c.get("prescribed") else "support"
        ax.plot(x[along][j], x[across][j] * 1e3, "v" if kind == "driven node" else "^",
                color="tab:red" if kind == "driven node" else "black", ms=10,
                label=kind if kind not in marked else None, zorder=5)
        marked.add(kind)
    ax.set_xlabel(f"{along} [m]")
    ax.set_ylabel(f"{across} [mm]")
    peak = summary.get("peak_load", 0.0)
    what = "Deformed shape at peak load"
    if peak > 0:
        what += f" ({peak / 1e3:.3g} kN, deflection {summary.get('deflection_at_peak', 0) * 1e3:.3g} mm)"
    ax.set_title(run_title(summary, what))
    ax.legend(loc="best")
    save(fig, out_dir, "shape_at_peak.png", written)


def verdict_line(profile, speed, summary, name, x, y, along, tag, i):
    """Marks where the path meets the structure's downhill line (summary.json "verdict_rule"),
    with the rock's verdict. Where it never reaches the line, the mark is the line's distance
    beyond the last row along the downhill direction (the path taken as heading downhill)."""
    rule = summary.get("verdict_rule")
    verdict = next((v for v in summary.get("verdicts", []) if v.get("name") == name), None)
    if not rule or not verdict or not along:
        return
    (dx, dy), (px, py) = rule["downhill_direction"], rule["line_point"]
    past = [(xk - px) * dx + (yk - py) * dy for xk, yk in zip(x, y)]  # [m] downhill of the line
    at = along[-1] - past[-1]
    for k in range(1, len(past)):
        if past[k - 1] <= 0.0 < past[k]:
            at = along[k - 1] + (along[k] - along[k - 1]) * (0.0 - past[k - 1]) / (past[k] - past[k - 1])
            break
    if past[0] > 0.0:
        at = along[0]
    label = f"structure's downhill line{tag}: {verdict['verdict']}"
    for ax in (profile, speed):
        ax.axvline(at, color=f"C{i}", ls="--", lw=1.0, label=label if ax is profile else None)


def plot_trajectory(trajectory, summary, out_dir, written):
    fig, (profile, speed) = plt.subplots(2, 1, figsize=(FIGSIZE[0], 7), sharex=True)  # [in] two panels
    for ax in (profile, speed):
        ax.grid(True, alpha=0.3)
    names = []
    for b in trajectory["body"]:
        if b not in names:
            names.append(b)
    for i, name in enumerate(names):
        rows = [j for j, b in enumerate(trajectory["body"]) if b == name]
        x = [trajectory["x"][j] for j in rows]
        y = [trajectory["y"][j] for j in rows]
        # Horizontal distance along the path [m]: the profile a rockfall engineer draws.
        along = [0.0]
        for k in range(1, len(rows)):
            along.append(along[-1] + math.hypot(x[k] - x[k - 1], y[k] - y[k - 1]))
        ground = [trajectory["ground_z"][j] for j in rows]
        tag = f" '{name}'" if len(names) > 1 else ""
        if any(not math.isnan(g) for g in ground):
            profile.plot(along, ground, color="saddlebrown", lw=2.0, label="ground under the rock" + tag)
        profile.plot(along, [trajectory["z"][j] for j in rows], color=f"C{i}", lw=1.5,
                     label="rock centre" + tag)
        speed.plot(along, [trajectory["speed"][j] for j in rows], color=f"C{i}", lw=1.5,
                   label="speed" + tag)
        verdict_line(profile, speed, summary, name, x, y, along, tag, i)
    profile.set_ylabel("z [m]")
    profile.legend(loc="best")
    speed.set_xlabel("horizontal distance travelled [m]")
    speed.set_ylabel("speed [m/s]")
    profile.set_title(run_title(summary, "Rock trajectory over the slope profile"))
    save(fig, out_dir, "trajectory.png", written)


def plot_stem_energy(stems, summary, out_dir, written):
    """One stacked bar per stem [kJ]; the energy the rocks lost to it as a black marker (the
    elastic part is its peak, so the stack may stand above the marker; kinetic energy left and
    energy passed on to other stems or the ground are not in the stack)."""
    fig, ax = new_figure()
    names = [s["name"] for s in stems]
    xs = list(range(len(stems)))
    parts = [("elastic at peak", "elastic_peak", "C0"), ("plastic", "plastic", "C3"),
             ("damping", "damping", "C2"), ("fracture", "fracture", "C1")]
    bottom = [0.0] * len(stems)
    for label, key, colour in parts:
        values = [s[key] / 1e3 for s in stems]  # [kJ]
        ax.bar(xs, values, bottom=bottom, color=colour, label=label, width=0.6)
        bottom = [b + v for b, v in zip(bottom, values)]
    ax.plot(xs, [s["rock_energy_lost"] / 1e3 for s in stems], "k_", markersize=30, mew=2.5,
            label="lost by the rocks to it")
    for x, s in zip(xs, stems):
        if s.get("broken_bonds", 0) > 0:
            ax.annotate(f"{s['broken_bonds']} broken", (x, bottom[x]), textcoords="offset points",
                        xytext=(0, 4), ha="center")
    ax.set_xlim(-0.8, len(stems) - 0.2)  # [bar slots] one stem: a bar, not the whole width
    ax.set_xticks(xs)
    ax.set_xticklabels(names, rotation=30 if len(names) > 6 else 0)
    ax.set_ylabel("energy [kJ]")
    ax.set_title(run_title(summary, "Energy taken by each stem"))
    ax.legend(loc="best")
    save(fig, out_dir, "stem_energy.png", written)


# --- Campaign folders ----------------------------------------------------------------------------
# campaign.json: "inputs" [{"name", ...}], "outputs" [names], "probabilities" [{"output", "input",
# "edges", "bins": [{"low", "high", "n", "classes": {class: {"k", "p", "low", "high"}}}]}],
# "sensitivity" {output: {input: rho}}. results.csv: index, seed, the inputs, the outputs, status,
# error; failed samples have empty output cells. JSON has no NaN: a value may be a string
# ("nan") or null where the campaign had none.

STOPPED = "stopped"  # the class of a rockfall verdict that a protection is judged by


def is_campaign(folder):
    return (os.path.isfile(os.path.join(folder, "results.csv"))
            and os.path.isfile(os.path.join(folder, "campaign.json")))


def as_number(value):
    """A float, or None for what is not a finite number (words, empty cells, "nan", null)."""
    if isinstance(value, bool) or value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def read_results(path):
    """results.csv as (header names, the rows of status "ok" as dicts of strings)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return [], []
    header = rows[0]
    ok = []
    for row in rows[1:]:
        record = dict(zip(header, row))
        if record.get("status", "") == "ok":
            ok.append(record)
    return header, ok


def numeric_columns(names, rows):
    """The names whose cells, in the rows given, are all numbers or empty, with one number at
    least: {name: [float or None per row]}."""
    columns = {}
    for name in names:
        cells = [r.get(name, "") for r in rows]
        values = [as_number(c) for c in cells]
        words = [c for c, v in zip(cells, values) if v is None and c.strip().lower() not in ("", "nan")]
        if not words and any(v is not None for v in values):
            columns[name] = values
    return columns


def file_part(name):
    """An output name as part of a file name (anything but letters, digits, '.', '-', '_': '_')."""
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in name)


def wilson(k, n, z=1.959963984540054):
    """The Wilson 95 % interval of k of n (src/campaign/statistics.hpp), as campaign.json has it."""
    p, z2 = k / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return {"k": k, "p": p, "low": max(0.0, centre - half), "high": min(1.0, centre + half)}


def probability_classes(entry):
    """The classes to draw: "stopped" alone if any bin has it, else every class in order of
    first appearance."""
    classes = []
    for b in entry.get("bins", []):
        for c in b.get("classes", {}):
            if c not in classes:
                classes.append(c)
    return [STOPPED] if STOPPED in classes else classes


def plot_probabilities(campaign, out_dir, written):
    entries = [e for e in campaign.get("probabilities", []) if e.get("bins")]
    if not entries:
        return "campaign.json has no probabilities"
    cols = 1 if len(entries) == 1 else 2
    rows = math.ceil(len(entries) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(FIGSIZE[0], max(FIGSIZE[1], 3.6 * rows)),
                             squeeze=False)
    for ax in axes.flat[len(entries):]:
        ax.set_visible(False)
    for ax, entry in zip(axes.flat, entries):
        ax.grid(True, alpha=0.3)
        classes = probability_classes(entry)
        bins = [b for b in entry["bins"] if as_number(b.get("low")) is not None
                and as_number(b.get("high")) is not None]
        widths = [as_number(b["high"]) - as_number(b["low"]) for b in bins]
        # Classes side by side within a bin, so that their error bars do not hide each other.
        spread = 0.15 if len(classes) > 1 else 0.0
        for i, cls in enumerate(classes):
            shift = spread * (i / (len(classes) - 1) - 0.5) if len(classes) > 1 else 0.0
            xs, ps, below, above = [], [], [], []
            for b, w in zip(bins, widths):
                c = b.get("classes", {}).get(cls)
                if as_number(b.get("n")) in (None, 0.0):
                    continue  # no samples in the bin: no probability
                if c is None:  # a class absent from a bin with samples was never seen there
                    c = wilson(0, as_number(b["n"]))
                p = as_number(c.get("p"))
                if p is None:
                    continue
                lo, hi = as_number(c.get("low")), as_number(c.get("high"))
                xs.append(0.5 * (as_number(b["low"]) + as_number(b["high"])) + shift * w)
                ps.append(p)
                below.append(max(0.0, p - lo) if lo is not None else 0.0)
                above.append(max(0.0, hi - p) if hi is not None else 0.0)
            ax.errorbar(xs, ps, yerr=[below, above], fmt="o-", color=f"C{i}", capsize=4, lw=1.4,
                        ms=5, label=f"{cls}")
        for edge in entry.get("edges", []):
            if as_number(edge) is not None:
                ax.axvline(as_number(edge), color="gray", lw=0.6, alpha=0.4)
        ax.set_xlabel(entry.get("input", ""))
        ax.set_ylabel("probability")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"{entry.get('output', '')} (Wilson 95 % intervals)", fontsize="medium")
        ax.legend(loc="best", fontsize="small")
    fig.suptitle(campaign_title(campaign, "Probability of each class against the input"))
    save(fig, out_dir, "probability.png", written)
    return None


def campaign_title(campaign, what):
    name = campaign.get("name", "")
    counts = campaign.get("counts", {})
    tail = ""
    if "samples" in counts:
        tail = f" ({counts.get('ok', '?')} of {counts['samples']} samples ok)"
    return f"{what}\n{name}{tail}" if name else what + tail


def plot_scatters(campaign, results_path, out_dir, written, skipped):
    header, rows = read_results(results_path)
    if not rows:
        skipped.append("scatter_*.png: results.csv has no rows of status ok")
        return
    input_names = [i["name"] for i in campaign.get("inputs", []) if "name" in i]
    output_names = list(campaign.get("outputs", []))
    if not input_names or not output_names:
        # campaign.json without them: the columns between seed and status are inputs then outputs,
        # which results.csv alone cannot tell apart.
        skipped.append("scatter_*.png: campaign.json names no inputs or no outputs")
        return
    inputs = numeric_columns([n for n in input_names if n in header], rows)
    outputs = numeric_columns([n for n in output_names if n in header], rows)
    if not inputs:
        skipped.append("scatter_*.png: no numeric input in results.csv")
        return
    sensitivity = campaign.get("sensitivity", {})
    for out in output_names:
        if out not in outputs:
            continue
        names = [n for n in input_names if n in inputs]
        cols = min(3, len(names))
        nrows = math.ceil(len(names) / cols)
        fig, axes = plt.subplots(nrows, cols, figsize=(FIGSIZE[0], max(FIGSIZE[1], 3.2 * nrows)),
                                 squeeze=False)
        for ax in axes.flat[len(names):]:
            ax.set_visible(False)
        for ax, name in zip(axes.flat, names):
            pairs = [(x, y) for x, y in zip(inputs[name], outputs[out]) if x is not None and y is not None]
            ax.grid(True, alpha=0.3)
            ax.plot([p[0] for p in pairs], [p[1] for p in pairs], "o", color="tab:blue", ms=4,
                    alpha=0.7)
            ax.set_xlabel(name)
            ax.set_ylabel(out)
            rho = as_number(sensitivity.get(out, {}).get(name))
            if rho is not None:
                ax.set_title(f"Spearman ρ = {rho:.2f}", fontsize="medium")
        fig.suptitle(campaign_title(campaign, f"{out} against the inputs"))
        save(fig, out_dir, f"scatter_{file_part(out)}.png", written)
    if not outputs:
        skipped.append("scatter_*.png: no numeric output in results.csv")


def plot_campaign(folder):
    campaign = read_json(os.path.join(folder, "campaign.json"))
    out_dir = os.path.join(folder, "figures")
    os.makedirs(out_dir, exist_ok=True)
    written, skipped = [], []
    why = plot_probabilities(campaign, out_dir, written)
    if why:
        skipped.append(f"probability.png: {why}")
    plot_scatters(campaign, os.path.join(folder, "results.csv"), out_dir, written, skipped)
    print(f"wrote {len(written)} figure(s) into {out_dir}/: "
          + ", ".join(os.path.basename(p) for p in written))
    for s in skipped:
        print(f"  skipped {s}")
    return 0


# --- Main ----------------------------------------------------------------------------------------


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) == 2 else 2
    run_dir = argv[1]
    if is_campaign(run_dir):
        return plot_campaign(run_dir)
    history_path = os.path.join(run_dir, "history.csv")
    if not os.path.isfile(history_path):
        fail(f"'{run_dir}' has no history.csv: give the folder of a run (stemdem run --out DIR), "
             "or of a campaign (results.csv and campaign.json)")
    history, _, _ = read_table(history_path)
    if not history.get("time"):
        fail(f"{history_path} has no rows")
    summary = read_json(os.path.join(run_dir, "summary.json"))
    bonds_table = read_optional_table(os.path.join(run_dir, "bonds.csv"))
    bonds = bonds_table[0] if bonds_table else None
    bond_history_table = read_optional_table(os.path.join(run_dir, "bond_history.csv"))
    shape_table = read_optional_table(os.path.join(run_dir, "shape_at_peak.csv"))
    trajectory_table = read_optional_table(os.path.join(run_dir, "trajectory.csv"))

    out_dir = os.path.join(run_dir, "figures")
    os.makedirs(out_dir, exist_ok=True)
    written, skipped = [], []
    has_probe = "probe" in summary.get("inputs", {}) or any(
        v != 0 for v in history.get("load", []) + history.get("deflection", []))
    if has_probe:
        plot_load_deflection(history, summary, out_dir, written)
        plot_load_deflection_time(history, summary, out_dir, written)
    else:
        skipped.append("load_deflection.png, load_deflection_time.png: the run has no probe")
    plot_energy(history, summary, out_dir, written)
    if bond_history_table and bond_history_table[0].get("time"):
        why = plot_moment_rotation(bond_history_table[0], bonds, summary, out_dir, written)
        if why:
            skipped.append(f"moment_rotation.png: {why}")
    else:
        skipped.append("moment_rotation.png: no bond_history.csv")
    if shape_table and shape_table[0].get("node"):
        plot_shape(shape_table[0], summary, out_dir, written)
    else:
        skipped.append("shape_at_peak.png: no shape_at_peak.csv (the run has no probe or no peak)")
    if trajectory_table and trajectory_table[0].get("time"):
        plot_trajectory(trajectory_table[0], summary, out_dir, written)
    else:
        skipped.append("trajectory.png: no trajectory.csv (the run has no rock)")
    if summary.get("stems"):
        plot_stem_energy(summary["stems"], summary, out_dir, written)

    print(f"wrote {len(written)} figure(s) into {out_dir}/: "
          + ", ".join(os.path.basename(p) for p in written))
    for s in skipped:
        print(f"  skipped {s}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
        fail(f"{type(e).__name__}: {e}", code=1)
