// The 3-log impact of examples/rockfall/felled_logs_stop.toml: three spruce logs across the slope
// of the terrain grid, each against two anchored stumps, hit by a 1.1 m^3 clump rock at about
// 10 m/s. Two measures (docs/performance.md, "Rockfall structure"):
//   BM_RockfallSteps   steps per second of the model, a fixed number of steps from the start
//                      (the approach and the impact that breaks log 1), after compiling; counters: the
//                      steps, nodes, bonds and contacts, and the simulated seconds per wall second.
//   BM_RockfallRun     the wall time of the whole run (run/runner.hpp: the built-in recorders,
//                      no files written), on one core: the step is single-threaded.
// The goal: 3 s of simulated time in under 10 s of wall time on one core. After the
// benchmarks, the binary prints the StepProfile of the first STEPS steps.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "physics/step.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"

namespace {

const std::string kExample = std::string(STEMDEM_SOURCE_DIR) + "/examples/rockfall/felled_logs_stop.toml";
constexpr int kSteps = 40000;  // 0.51 s of simulated time: the approach, the impact on log 1 (0.37 s), its break (0.41 s)

const stemdem::CompiledScenario& scenario() {
  static const stemdem::CompiledScenario sc = stemdem::compile(stemdem::parse_scenario_file(kExample));
  return sc;
}

void BM_RockfallSteps(benchmark::State& bench) {
  using namespace stemdem;
  const CompiledScenario& sc = scenario();
  double simulated = 0.0;  // [s]
  std::size_t contacts = 0;
  for (auto _ : bench) {
    bench.PauseTiming();
    State state = sc.initial_state;
    bench.ResumeTiming();
    for (int k = 0; k < kSteps; ++k) step(sc.model, state);
    benchmark::DoNotOptimize(state.position.data());
    simulated = state.time;
    contacts = state.contacts.active.size();
  }
  const double steps = static_cast<double>(bench.iterations()) * kSteps;
  bench.counters["steps_per_second"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  bench.counters["simulated_s_per_s"] =
      benchmark::Counter(simulated * static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
  bench.counters["steps"] = kSteps;
  bench.counters["dt_us"] = 1e6 * simulated / kSteps;
  bench.counters["nodes"] = sc.model.node_count();
  bench.counters["bonds"] = sc.model.bond_count();
  bench.counters["contacts_at_end"] = static_cast<double>(contacts);
}

BENCHMARK(BM_RockfallSteps)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RockfallRun(benchmark::State& bench) {
  using namespace stemdem;
  const CompiledScenario& sc = scenario();
  RunResult r;
  for (auto _ : bench) {
    r = run(sc);
    benchmark::DoNotOptimize(r.end_time);
  }
  bench.counters["simulated_s"] = r.end_time;
  bench.counters["steps"] = static_cast<double>(r.steps);
  bench.counters["steps_per_second"] =
      benchmark::Counter(static_cast<double>(r.steps) * static_cast<double>(bench.iterations()),
                         benchmark::Counter::kIsRate);
}

BENCHMARK(BM_RockfallRun)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void print_profile() {
  using namespace stemdem;
  const CompiledScenario& sc = scenario();
  State state = sc.initial_state;
  StepProfile profile;
  for (int k = 0; k < kSteps; ++k) step(sc.model, state, &profile);
  std::printf("\nStepProfile of the first %d steps (t = 0 .. %.3f s, %d nodes, %d bonds):\n%s", kSteps,
              state.time, sc.model.node_count(), sc.model.bond_count(), format_profile(profile).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_profile();
  return 0;
}
