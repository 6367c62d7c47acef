// Steps of a scene with contacts: N stems of 20 segments, clamped at both ends, pressed 1 mm into
// the ground, each pressed 5 mm by a block (sphere), for N = 10, 100, 1000: every stem node is in
// contact with the ground and every block with its stem, all the time. items_per_second counts colliders
// (segments + spheres) stepped per second: flat when the contact search is linear.
// After the benchmarks, the binary prints the StepProfile of a run of the scene for N = 100.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "physics/step.hpp"
#include "scenario/compile.hpp"
#include "validation/cases.hpp"

namespace {

stemdem::CompiledScenario scene(int n) {
  using namespace stemdem;
  ScenarioSpec spec = beam_scenario(validation_wood(), straight_stem("s0", 1.0, 0.08, 20), 1.0);
  spec.stems.clear();
  spec.simulation.gravity = Vec3::Zero();
  const int per_row = 32;
  for (int k = 0; k < n; ++k) {
    StemSpec stem = straight_stem("s" + std::to_string(k), 1.0, 0.08, 20);
    const double y = 0.1 * (k % per_row), x = 1.1 * (k / per_row);  // 2 cm apart
    stem.start = Vec3(x, y, 0.039);
    stem.end = Vec3(x + 1.0, y, 0.039);
    spec.stems.push_back(stem);
    for (int end : {0, -1}) {
      SupportSpec clamp;
      clamp.node.stem = stem.name;
      clamp.node.node = end;
      clamp.fixed = {Dof::X, Dof::Y, Dof::Z, Dof::RX, Dof::RY, Dof::RZ};
      spec.supports.push_back(clamp);
    }
    BodySpec ball;
    ball.name = "b" + std::to_string(k);
    ball.shape = BodyShapeSpec::Sphere;
    ball.material = "rock";
    ball.position = Vec3(x + 0.5, y, 0.124);  // 5 mm into the stem
    ball.radius = 0.05;
    spec.bodies.push_back(ball);
  }
  BodySpec ground;
  ground.name = "ground";
  ground.shape = BodyShapeSpec::Plane;
  ground.material = "ground";
  ground.normal = Vec3::UnitZ();
  spec.bodies.push_back(ground);
  for (const char* other : {"rock", "ground"}) {
    ContactLawSpec law;
    law.material_a = "wood";
    law.material_b = other;
    law.stiffness = 1e7;
    law.restitution = 0.5;
    law.friction = 0.5;
    spec.contact_laws.push_back(law);
  }
  return compile(spec);
}

void BM_ContactScene(benchmark::State& bench) {
  using namespace stemdem;
  const int n = static_cast<int>(bench.range(0));
  const CompiledScenario sc = scene(n);
  State state = sc.initial_state;
  for (int k = 0; k < 200; ++k) step(sc.model, state);
  for (auto _ : bench) {
    step(sc.model, state);
    benchmark::DoNotOptimize(state.position.data());
  }
  bench.SetItemsProcessed(bench.iterations() * (sc.model.bond_count() + n));
  bench.counters["contacts"] = static_cast<double>(state.contacts.active.size());
  bench.counters["segments"] = sc.model.bond_count();
}

BENCHMARK(BM_ContactScene)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void print_profile() {
  using namespace stemdem;
  const int n = 100;
  const CompiledScenario sc = scene(n);
  State state = sc.initial_state;
  for (int k = 0; k < 200; ++k) step(sc.model, state);
  StepProfile profile;
  for (int k = 0; k < 500; ++k) step(sc.model, state, &profile);
  std::printf("\nStepProfile of 500 steps, N = %d (%d segments, %zu contacts):\n%s", n,
              sc.model.bond_count(), state.contacts.active.size(), format_profile(profile).c_str());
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
