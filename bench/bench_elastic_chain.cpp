// Steps of an elastic chain (one stem of N nodes, clamped at its base, vibrating after a
// transverse kick), for N = 10 ... 100 000. items_per_second is node-steps per second.
#include <benchmark/benchmark.h>

#include "physics/model.hpp"
#include "physics/state.hpp"
#include "physics/step.hpp"
#include "physics/timestep.hpp"

namespace {

stemdem::Model chain_model(int nodes) {
  using namespace stemdem;
  Model m;
  StemMaterial mat;
  mat.youngs_modulus = 12e9;
  mat.shear_modulus = 12e9 / 16.0;
  mat.density = 900.0;
  mat.modulus_of_rupture = 50e6;
  mat.elastic_limit = 30e6;
  mat.alpha_nl = 0.2;
  mat.alpha_unld = 1.2;
  StemGeometry g;
  g.end = Vec3(0.05 * (nodes - 1), 0.0, 0.0);  // 5 cm segments, 8 cm diameter
  g.base_radius = g.top_radius = 0.04;
  g.segments = nodes - 1;
  append_stem(m, "chain", g, mat);
  ConstrainedNode clamp;
  clamp.node = 0;
  clamp.mask = 0b111111;
  m.constrained_nodes.push_back(clamp);
  m.time_step = 0.4 * stability_limit(m).critical_time_step;
  return m;
}

void BM_ElasticChain(benchmark::State& bench) {
  using namespace stemdem;
  const int nodes = static_cast<int>(bench.range(0));
  const Model model = chain_model(nodes);
  State state = make_initial_state(model);
  for (int k = 1; k < nodes; ++k) state.velocity[k] = Vec3(0.0, 0.3, 0.2);  // [m/s] small kick
  initialize_dynamics(model, state);
  for (auto _ : bench) {
    step(model, state);
    benchmark::DoNotOptimize(state.position.data());
  }
  bench.SetItemsProcessed(bench.iterations() * nodes);
  bench.counters["nodes"] = nodes;
}

BENCHMARK(BM_ElasticChain)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000);

}  // namespace

BENCHMARK_MAIN();
