// Steps of an elastic chain (one stem of N nodes, clamped at its base, vibrating after a
// transverse kick), for N = 10 ... 100 000. items_per_second is node-steps per second.
//
// BM_BondArithmetic is the yardstick: a bare loop of the bond arithmetic alone over the same
// chain (frame, relative rotation, local forces and moments, back to the world, onto the nodes),
// without the rest of a step (kicks, drift) and without the bookkeeping of a bond (energies,
// plasticity, failure, damping, outputs). items_per_second is bonds per second.
//
// After the benchmarks, the binary prints the ratio chain / bare for N = 1000, measured
// interleaved (the best thread CPU time of many short rounds of each), so that it holds on a
// loaded machine, and the StepProfile of a run of the chain.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <vector>

#include "physics/bond.hpp"
#include "physics/model.hpp"
#include "physics/state.hpp"
#include "physics/step.hpp"
#include "physics/timestep.hpp"

namespace {

using namespace stemdem;

Model chain_model(int nodes) {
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

State kicked_chain(const Model& model) {
  State state = make_initial_state(model);
  for (int k = 1; k < model.node_count(); ++k) state.velocity[k] = Vec3(0.0, 0.3, 0.2);  // [m/s]
  initialize_dynamics(model, state);
  return state;
}

// The bond arithmetic of evaluate_bond (bond.cpp), bare: the bending moment is the elastic one,
// k_Elast theta, with no state.
void bare_bond_pass(const Model& m, const State& s, std::vector<Vec3>& force, std::vector<Vec3>& torque) {
  std::fill(force.begin(), force.end(), Vec3::Zero());
  std::fill(torque.begin(), torque.end(), Vec3::Zero());
  for (const BondParams& b : m.bonds) {
    const Quat& qi = s.orientation[b.node_i];
    Quat q_rel = qi.conjugate() * s.orientation[b.node_j];
    if (q_rel.w() < 0.0) q_rel.coeffs() = -q_rel.coeffs();
    const double inv_norm = 1.0 / std::sqrt(2.0 * (1.0 + q_rel.w()));
    const Quat half(inv_norm * (1.0 + q_rel.w()), inv_norm * q_rel.x(), inv_norm * q_rel.y(),
                    inv_norm * q_rel.z());
    const Mat3 r_m = (qi * half).toRotationMatrix();
    const Vec3 theta = rotation_vector(q_rel);
    const Vec3 d = s.position[b.node_j] - s.position[b.node_i];
    const Vec3 d_local = r_m.transpose() * d;
    const Vec3 f_local(b.k_normal * (d_local.x() - b.rest_length), b.k_shear * d_local.y(),
                       b.k_shear * d_local.z());
    const Vec3 m_local(b.k_twist * theta.x(), b.bending.k_elast * theta.y(),
                       b.bending.k_elast * theta.z());
    const Vec3 f_world = r_m * f_local;
    const Vec3 m_world = r_m * m_local;
    const Vec3 arm_torque = 0.5 * d.cross(f_world);
    force[b.node_i] += f_world;
    force[b.node_j] -= f_world;
    torque[b.node_i] += arm_torque + m_world;
    torque[b.node_j] += arm_torque - m_world;
  }
}

void BM_ElasticChain(benchmark::State& bench) {
  const int nodes = static_cast<int>(bench.range(0));
  const Model model = chain_model(nodes);
  State state = kicked_chain(model);
  for (auto _ : bench) {
    step(model, state);
    benchmark::DoNotOptimize(state.position.data());
  }
  bench.SetItemsProcessed(bench.iterations() * nodes);
  bench.counters["nodes"] = nodes;
}

void BM_BondArithmetic(benchmark::State& bench) {
  const int nodes = static_cast<int>(bench.range(0));
  const Model model = chain_model(nodes);
  State state = kicked_chain(model);
  for (int k = 0; k < 200; ++k) step(model, state);  // bent and turned a little
  std::vector<Vec3> force(state.force.size()), torque(state.torque.size());
  for (auto _ : bench) {
    bare_bond_pass(model, state, force, torque);
    benchmark::DoNotOptimize(force.data());
    benchmark::DoNotOptimize(torque.data());
  }
  bench.SetItemsProcessed(bench.iterations() * model.bond_count());
  bench.counters["bonds"] = model.bond_count();
}

BENCHMARK(BM_ElasticChain)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000);
BENCHMARK(BM_BondArithmetic)->Arg(1000);

// The CPU time of this thread [s]: what the other work on a loaded machine takes is left out.
double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The smaller of `best` and the CPU time [s] of one call of `run`, averaged over `calls` calls.
template <class Run>
double best_time(int calls, Run&& run, double best) {
  const double start = thread_seconds();
  for (int k = 0; k < calls; ++k) run();
  return std::min(best, (thread_seconds() - start) / calls);
}

void print_ratio_and_profile() {
  const int nodes = 1000;
  const Model model = chain_model(nodes);
  State state = kicked_chain(model);
  State bare_state = state;
  for (int k = 0; k < 200; ++k) step(model, bare_state);
  std::vector<Vec3> force(state.force.size()), torque(state.torque.size());
  double chain = 1e30, bare = 1e30;
  for (int round = 0; round < 200; ++round) {
    chain = best_time(20, [&] { step(model, state); }, chain);
    bare = best_time(20, [&] {
      bare_bond_pass(model, bare_state, force, torque);
      benchmark::DoNotOptimize(force.data());
    }, bare);
  }
  const double chain_rate = nodes / chain, bare_rate = model.bond_count() / bare;
  std::printf("\nN = %d, best CPU time of 200 interleaved rounds of 20 calls:\n", nodes);
  std::printf("  chain %.2f M node-steps/s, bare bond arithmetic %.2f M bonds/s, chain/bare %.3f\n",
              chain_rate * 1e-6, bare_rate * 1e-6, chain_rate / bare_rate);

  StepProfile profile;
  for (int k = 0; k < 5000; ++k) step(model, state, &profile);
  std::printf("\nStepProfile of 5000 steps, N = %d (the clock reads add to the step):\n%s", nodes,
              format_profile(profile).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_ratio_and_profile();
  return 0;
}
