// The laboratory examples solved both ways (docs/performance.md, "Static solver"): the wall time
// of a whole run (run/runner.hpp, the built-in recorders, no files written) of
//   examples/three_point_bending.toml  nodes driven at mid-span, 20 segments, to failure;
//   examples/press_three_point.toml    cylinder supports and nose, 24 segments, to failure;
// with solver = "dynamic" (the files as they are) and "static" (the same model as a sequence of
// equilibria, run/equilibrium.hpp). Counters: the steps (dynamic: time steps; static: load
// steps), the peak and first-yield loads, so that the two solvers' answers sit next to their costs.
#include <benchmark/benchmark.h>

#include <string>

#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

namespace {

using namespace stemdem;

CompiledScenario lab_scenario(const char* example, SolverKind solver) {
  ScenarioSpec spec = parse_scenario_file(std::string(STEMDEM_SOURCE_DIR) + "/examples/" + example);
  spec.output.vtk_interval.reset();
  spec.simulation.solver = solver;
  return compile(spec);
}

void run_lab(benchmark::State& bench, const char* example, SolverKind solver) {
  const CompiledScenario sc = lab_scenario(example, solver);
  RunResult r;
  for (auto _ : bench) {
    r = run(sc);
    // (On an integer: GCC 12 with benchmark's "+m,r" constraint on a double read the peak load
    // back as 0 here, while the run had it right.)
    benchmark::DoNotOptimize(r.steps);
    }
  bench.counters["steps"] = static_cast<double>(r.steps);
  bench.counters["peak_load_N"] = r.peak_load;
  bench.counters["first_yield_load_N"] = r.first_yield_load;
}

void BM_ThreePointDynamic(benchmark::State& b) { run_lab(b, "three_point_bending.toml", SolverKind::Dynamic); }
void BM_ThreePointStatic(benchmark::State& b) { run_lab(b, "three_point_bending.toml", SolverKind::Static); }
void BM_PressDynamic(benchmark::State& b) { run_lab(b, "press_three_point.toml", SolverKind::Dynamic); }
void BM_PressStatic(benchmark::State& b) { run_lab(b, "press_three_point.toml", SolverKind::Static); }

BENCHMARK(BM_ThreePointDynamic)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ThreePointStatic)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PressDynamic)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PressStatic)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
