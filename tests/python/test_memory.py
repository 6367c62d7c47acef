# No memory leak across many runs in one process (docs/python.md: Results own numpy
# copies; views are "valid until the next step/restore"). The resident set size (RSS,
# /proc/self/statm) after 50 runs (allocator and caches warm) and after 500 runs must not grow
# by more than 5 MB.
# The bound: a run here keeps a history table of N rows x 30 columns x 8 B (N = 500 rows:
# 0.005 s at one row per 1e-5 s), about 0.12 MB, plus bond history and bonds; a leak of one
# history table per run would grow the RSS by 450 x 0.12 MB = 54 MB over runs 50..500, ten times
# the bound (checked below from the tables' own sizes). Python's and glibc's allocators keep a few
# MB of free lists, which is why the bound is not 0.

import gc
import os

import pytest

BOUND = 5 * 2**20  # [B]
RUNS, WARM = 500, 50


def rss():
    """Resident set size [B] of this process."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def table_bytes(r):
    return sum(a.nbytes for a in r.history.values())


@pytest.fixture
def tiny(stemdem, examples):
    sc = stemdem.Scenario(examples / "single_bond_cyclic.toml")
    sc["simulation.duration"] = 0.005   # [s] ~1900 steps of 2.6 us: a few ms a run
    sc["output.history_interval"] = 1e-5  # [s] 500 rows
    return sc


def measure(body):
    """RSS growth [B] from after run WARM to after run RUNS of body(i); and a Result."""
    r = None
    for i in range(RUNS):
        r = body(i)
        if i + 1 == WARM:
            gc.collect()
            at_warm = rss()
    gc.collect()
    return rss() - at_warm, r


def test_runs_do_not_leak(stemdem, tiny):
    growth, r = measure(lambda i: stemdem.run(tiny))
    assert r.history["time"].size >= 500
    assert (RUNS - WARM) * table_bytes(r) > 10 * BOUND  # the bound would see a leaked table
    assert growth < BOUND, f"RSS grew by {growth / 2**20:.1f} MB over {RUNS - WARM} runs"


def test_scenario_edits_and_runs_do_not_leak(stemdem, tiny):
    def body(i):
        sc = tiny.copy()
        sc["materials.fresh_spruce.modulus_of_rupture"] = 51e6 + 1e3 * i
        sc["simulation.duration"] = 0.005 + 1e-6 * (i % 7)
        sc.to_toml()
        sc.to_dict()
        r = stemdem.run(sc)
        assert r.summary["inputs"]["stems"][0]["material"]["modulus_of_rupture"] == 51e6 + 1e3 * i
        return r

    growth, _ = measure(body)
    assert growth < BOUND, f"RSS grew by {growth / 2**20:.1f} MB over {RUNS - WARM} runs"


def test_simulations_and_checkpoints_do_not_leak(stemdem, tiny):
    def body(i):
        sim = stemdem.Simulation(tiny)
        sim.step(100)
        cp = sim.checkpoint()
        positions = sim.positions  # a view, dropped with the simulation
        sim.run_until(0.5 * sim.end_time)
        sim.restore(cp)
        data = bytes(cp)
        assert len(data) > 0 and positions.shape == (2, 3)
        return sim.run()

    growth, _ = measure(body)
    assert growth < BOUND, f"RSS grew by {growth / 2**20:.1f} MB over {RUNS - WARM} runs"
