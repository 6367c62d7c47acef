# The GIL is released while a simulation runs (docs/python.md: "The GIL is released
# while it runs: threads run simulations in parallel"). Registered RUN_SERIAL: it measures wall
# times on the 2 cores of this machine.
#   (1) while a thread runs a ~1 s simulation, the main thread counts in a Python loop; a held GIL
#       would let it count almost nothing, a released one lets it count at a good fraction of its
#       rate alone;
#   (2) two threads with two ~1.5 s simulations take about the time of one:
#       wall(two in parallel) < 1.5 wall(one) (2.0 when serialised), the best of up to 5 trials
#       after a warm-up; and both results equal a single-thread run bit for bit.

import threading
import time

import pytest

from conftest import WALL_KEYS, assert_columns_equal, without


def stretched(stemdem, path, wall_target):
    """The scenario with its duration set for about wall_target seconds of this machine."""
    sc = stemdem.Scenario(path)
    r = stemdem.run(sc)
    sc["simulation.duration"] = min(sc["simulation.duration"] * wall_target
                                    / max(r.wall_seconds, 0.02), 5.0)
    return sc


def count_for(seconds, done):
    """Counts in a Python loop until `done` is set or for `seconds`: (count, seconds)."""
    n, t0 = 0, time.perf_counter()
    while not done.is_set() and time.perf_counter() - t0 < seconds:
        n += 1
    return n, time.perf_counter() - t0


def rate_alone():
    n, seconds = count_for(0.3, threading.Event())
    return n / seconds


def test_the_gil_is_released_while_running(stemdem, examples):
    sc = stretched(stemdem, examples / "drop_weight_break.toml", 1.0)
    alone = rate_alone()
    results, done = [], threading.Event()

    def work():
        results.append(stemdem.run(sc))
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.05)  # let it enter the C++ run
    n, seconds = count_for(10.0, done)
    worker.join()
    assert results and results[0].wall_seconds > 0.5, "the run is too short to tell"
    assert seconds > 0.3
    assert n / seconds > 0.25 * alone, (n / seconds, alone)


def _assert_same(a, b):
    assert without(a.summary, WALL_KEYS) == without(b.summary, WALL_KEYS)
    assert_columns_equal(a.history, b.history, "history")
    assert_columns_equal(a.bonds, b.bonds, "bonds")


def test_two_threads_run_in_parallel(stemdem, examples):
    sc = stretched(stemdem, examples / "drop_weight_break.toml", 1.5)
    single = stemdem.run(sc)  # warm-up, and the single-thread reference
    best_one, best_two = float("inf"), float("inf")
    pair = []
    for _ in range(5):  # up to 5 trials: a passing load of the machine does not fail it
        t0 = time.perf_counter()
        one = stemdem.run(sc)
        best_one = min(best_one, time.perf_counter() - t0)
        out = [None, None]

        def work(k):
            out[k] = stemdem.run(sc)

        threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        best_two = min(best_two, time.perf_counter() - t0)
        pair = out
        _assert_same(one, single)
        if best_two < 1.5 * best_one:
            break
    assert best_one > 0.7, "the run is too short to time"
    assert best_two < 1.5 * best_one, (best_two, best_one)
    _assert_same(pair[0], pair[1])
    _assert_same(pair[0], single)


def test_simulation_steps_release_the_gil(stemdem, examples):
    sc = stretched(stemdem, examples / "drop_weight_break.toml", 1.0)
    results, done = [], threading.Event()

    def work():
        sim = stemdem.Simulation(sc)
        while not sim.done:
            sim.step(100000)
        results.append(sim.result())
        done.set()

    alone = rate_alone()
    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.05)
    n, seconds = count_for(10.0, done)
    worker.join()
    assert results and seconds > 0.3
    assert n / seconds > 0.25 * alone
    _assert_same(results[0], stemdem.run(sc))
