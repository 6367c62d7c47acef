"""stemdem: discrete element simulation of fresh wood stems and felled-tree rockfall protection.

The Python API of the stemdem library (docs/python.md). It calls the same C++ library as the
`stemdem` command line and gives the same numbers, bit for bit:

    import stemdem
    sc = stemdem.Scenario("examples/drop_weight_break.toml")
    sc["materials.fresh_spruce.modulus_of_rupture"] = 48e6   # [Pa], checked like the file
    r = stemdem.run(sc)
    r.broken, r.peak_load, r.history["load"]                  # numpy arrays

Scenario, run and Result; Simulation for a run step by step; validate, calibrate and campaign
for the studies. Input errors raise InputError, unstable runs SimulationError, each with the
message the command line prints; Ctrl-C raises KeyboardInterrupt. The C++ code runs without the
GIL, so threads run simulations in parallel.
"""
import csv as _csv
import json as _json
import os as _os
import sys as _sys

import numpy as _np

from . import _stemdem
from ._stemdem import (Checkpoint, InputError, Progress, Scenario, SimulationError, __version__,
                       validation_groups)

__all__ = ["Scenario", "run", "Result", "Simulation", "Checkpoint", "Progress", "modes", "validate",
           "calibrate", "campaign", "CampaignResult", "InputError", "SimulationError",
           "validation_groups", "__version__"]


def _scenario_of(scenario):
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, bytes, _os.PathLike)):
        return Scenario(scenario)
    raise TypeError("expected a stemdem.Scenario or the path of a scenario file, got "
                    f"{type(scenario).__name__}")


def _print_progress(p):
    fraction = min(1.0, p.time / p.end_time) if p.end_time > 0 else 0.0
    print(f"progress: {100 * fraction:.1f}% t = {p.time:.4g}/{p.end_time:.4g} s, "
          f"{p.steps_per_second:.3g} steps/s, about {p.seconds_left:.0f} s left",
          file=_sys.stderr, flush=True)


class Result:
    """What a run gave: the outputs of `stemdem run` as Python objects.

    summary        dict: summary.json
    history        dict name -> numpy array: history.csv's columns (history_units: their units)
    bond_history   dict name -> numpy array: bond_history.csv (bond_history_units)
    bonds          dict name -> numpy array: bonds.csv, the final state of every bond
    shape_at_peak  dict name -> numpy array (shape_at_peak.csv), or None without a probe peak
    trajectories   dict rock name -> dict of arrays (trajectory.csv): time, position (n, 3), ...
    failures       list of dicts: stem, bond (in the stem), time [s], position [m], moment [N*m]
    yields         list of dicts, likewise: the first yield of each bond
    bodies, energy, verdicts, verdict   from the summary
    peak_load [N], deflection_at_peak [m], elastic_stiffness [N/m], first_yield_load [N],
    first_yield_time [s] (-1: never), end_time [s], steps, time_step [s], wall_seconds [s],
    stopped_after_failure, stop_reason (why a run ended early by itself, e.g. the static solver's
    "no equilibrium after the failure of bond B at t = ...", else ""), broken (any failure),
    probes (list of dicts of [[output.probes]]: name, peak_load [N], deflection_at_peak [m]),
    out (the folder or None), files (written there)
    """

    def __init__(self, fields):
        self.__dict__.update(fields)

    @property
    def broken(self):
        return len(self.failures) > 0

    @property
    def bodies(self):
        return self.summary.get("bodies", [])

    @property
    def energy(self):
        return self.summary["energy"]

    @property
    def verdicts(self):
        return self.summary.get("verdicts", [])

    @property
    def verdict(self):
        return self.summary.get("verdict")

    def __repr__(self):
        what = f"{len(self.failures)} failure(s)" if self.failures else "no failure"
        return (f"<stemdem.Result t = {self.end_time:.4g} s, {self.steps} steps, {what}"
                + (f", verdict {self.verdict}" if self.verdict else "") + ">")


def run(scenario, out=None, progress=None, checkpoint_interval=None):
    """Runs a scenario (a Scenario or a file's path) and returns its Result.

    out: a folder to write the files of `stemdem run SCENARIO --out DIR` into (None: nothing is
    written). progress: a callable taking a Progress, called about once a second, or True for a
    line on stderr. checkpoint_interval [s]: with out, the simulated time between checkpoints.
    """
    if progress is True:
        progress = _print_progress
    fields = _stemdem._run(_scenario_of(scenario), out, progress, checkpoint_interval)
    return Result(fields)


class Simulation(_stemdem.Simulation):
    """A run taken step by step: step(n), run_until(t), run(); views of the state (positions,
    velocities, bond_states, ...: read-only numpy arrays onto the C++ state, valid until the next
    step); checkpoint() and restore(cp)."""

    def __init__(self, scenario):
        super().__init__(_scenario_of(scenario))

    def result(self):
        """The Result of the run so far, as if it ended here (the simulation can go on)."""
        return Result(self._result())

    def run(self):
        """Runs to the end and returns the Result (the same as stemdem.run's)."""
        self.step(_sys.maxsize)
        return self.result()


def modes(scenario, count=10, out=None):
    """Natural frequencies and mode shapes of a scenario's stems (a Scenario or a file's path),
    as `stemdem modes SCENARIO --count K [--out DIR]` (docs/modes.md): a dict with modes (list of
    dicts by increasing frequency: frequency [Hz], period [s], motion, shares (dict motion ->
    share of the kinetic energy), shape (numpy (nodes, 6): translations [m], rotations [rad],
    largest translation 1)), free_dofs, held_dofs, out and files (written there, out given)."""
    return _stemdem._modes(_scenario_of(scenario), int(count), out)


def validate(group=None):
    """The validation suite (or one group of it, see validation_groups()): a list of dicts with
    the fields of `stemdem validate --json`."""
    return _stemdem._validate(group)


def calibrate(experiments, out=None, fix=None, strain_rate_factor=False, segments=None,
              starts=None, threads=None, progress=None, solver="static"):
    """Calibrates the stem model on experiment files (docs/calibration.md), as
    `stemdem calibrate EXPERIMENTS... [--fix NAME=VALUE]...` does, and returns the content of
    calibration.json (a dict). out: also write the output files there (not the figure).
    fix: dict name -> value [SI] of parameters held. progress: callable(evaluations, best_J).
    solver: how quasi-static experiments are simulated, "static" (equilibria) or "dynamic"."""
    if isinstance(experiments, (str, bytes, _os.PathLike)):
        experiments = [experiments]
    items = [f"{name}={float(value)!r}" for name, value in (fix or {}).items()]
    fields = _stemdem._calibrate(list(experiments), out, items, bool(strain_rate_factor),
                                 segments or 0, str(solver), starts or 0, threads or 0, progress)
    return fields["calibration"]


def _read_results_csv(path):
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        cells = [row[k] for row in body]
        try:
            columns[name] = _np.array([float(c) if c != "" else _np.nan for c in cells])
        except ValueError:
            columns[name] = _np.array(cells, dtype=str)
    return columns


class CampaignResult:
    """A campaign's outputs: summary (campaign.json as a dict), results (results.csv's columns:
    numbers as float64 arrays, words as str arrays; empty cells NaN), out (the folder), counts."""

    def __init__(self, out, counts):
        self.out = out
        self.counts = counts
        summary = _os.path.join(out, "campaign.json")
        with open(summary) as f:
            self.summary = _json.load(f)
        self.results = _read_results_csv(_os.path.join(out, "results.csv"))

    def __repr__(self):
        return (f"<stemdem.CampaignResult {self.counts['recorded']} samples "
                f"({self.counts['ok']} ok, {self.counts['failed']} failed) in {self.out}>")


def campaign(file, out=None, jobs=None, shard=None, progress=None):
    """Runs a campaign file (docs/campaigns.md) as `stemdem campaign FILE --out OUT --jobs N
    [--shard I/N]` does, resuming what OUT holds, and returns a CampaignResult. out defaults to
    out/NAME; jobs to the cores this process may use; shard is "I/N" or (I, N). progress: a
    callable taking a dict (total, done, failed, ran_now, wall_seconds, seconds_left)."""
    if isinstance(shard, tuple):
        shard = f"{shard[0]}/{shard[1]}"
    fields = _stemdem._campaign(file, out, jobs or 0, shard or "", progress)
    return CampaignResult(fields["out"], fields["counts"])
