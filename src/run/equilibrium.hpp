#pragma once
// The static solver ([simulation] solver = "static"; docs/model.md, "Static solver"): the model
// solved as a sequence of equilibria along its load and displacement histories.
//
// At each load time t the free DOFs u satisfy R(u) = f_ext(t) + f_bonds(u) + f_contacts(u, t) = 0:
// f_ext the point loads F_l factor_l(t) and the weights m_n g; f_bonds the bonds' forces from the
// last equilibrium's (committed) states (physics/tangent.hpp); f_contacts frictionless penalty
// contacts of the stem segments with the fixed and prescribed cylinders and spheres,
// F = F_n(delta) n (the normal law's elastic part), shared by the segment's nodes with the
// barycentric weights (1 - s, s), the joints' shared spheres taken off once (inclusion-exclusion
// over the stem's capsules: a continuous force). Blocked DOFs stay, prescribed ones are set to
// displacement(t), kinematic bodies are at their velocity histories integrated to t. Newton
//   (K_ff + eps I) du_f = R_f - K_fc du_c,   K = K_bonds (tangent.hpp) + K_contacts
// (eps = 1e-9 of the largest diagonal term of each kind: a rigid motion nothing loads, as a stem
// on rollers along their axes, does not make K singular; a loaded one still finds no equilibrium)
// until |R_f| <= 1e-9 of the force scale (a floor of the round-off of the stiffest spring); the
// factorised tangent is kept while it contracts the residual tenfold (modified Newton), across
// load steps too. A load step that does not converge in 50 iterations is halved, up to 10 times,
// then SimulationError. Events are found exactly: a step in which a bond first yields or reaches
// M_Rupt is searched on the load time (regula falsi on the event distance, to 1e-9 of the
// duration) for the equilibrium where the first does; a failing bond is then broken and the
// equilibrium solved again at that load without it; when there is none the run stops there
// ("no equilibrium after the failure of bond B"), which is no error.
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "physics/state.hpp"
#include "scenario/compile.hpp"

namespace stemdem {

// The load times of a static run, ascending, the last the duration: the history rows (multiples
// of output.history_interval) and every breakpoint of the motion, load-ramp and body-velocity
// histories, so that each leg of a piecewise-linear history is exact. row[k]: times[k] is a row.
struct LoadTimes {
  std::vector<double> times;  // [s]
  std::vector<char> row;
};
LoadTimes static_load_times(const CompiledScenario& scenario);

class EquilibriumSolver {
 public:
  explicit EquilibriumSolver(const CompiledScenario& scenario);
  // Replaces the initial state of a static run by the equilibrium at its time under the weights
  // and the loads then; its energy is the ledger's start (initial_energy). SimulationError if none.
  void start(State& state);
  // Advances `state` from the equilibrium at state.time to the one at t (> state.time). on_event
  // receives the state at each intermediate equilibrium where a bond first yields or reaches
  // M_Rupt (the latter before it is broken). Returns "" or, when the run must stop, why.
  // SimulationError when a load step finds no equilibrium before a failure.
  std::string advance(State& state, double t, const std::function<void(const State&)>& on_event);

  int newton_iterations() const { return iterations_; }  // in all, so far

 private:
  struct Pair {  // a stem segment (bond) and a body that may touch it
    BondIndex bond;
    int body;
    std::int32_t law;
  };
  struct Touch {  // a segment in contact with a body at the iterate, or a joint's sphere
    std::size_t pair;  // the segment's pair (for a joint: the segment that ends there)
    NodeIndex node_i, node_j;  // node_j < 0: a joint (one node)
    double sign;       // +1 a segment, -1 a joint (counted once: inclusion-exclusion)
    double reach;      // [m] sum of the radii
    Vec3 axis_a, axis_b;  // [m] the body's axis (a sphere: both its centre)
    double s;          // on the segment, in [0, 1]
    double t;          // on the body's axis, in [0, 1]
    double overlap;    // [m]
    Vec3 normal;       // from the body to the segment
    double r_eff;      // [m]
  };
  void add_touch(std::size_t pair, NodeIndex node_i, NodeIndex node_j, double sign, double radius);
  bool live_joint_after(std::span<const BondState> committed, BondIndex b) const;
  double prescribed(std::size_t constrained, int d, double t) const;
  void body_positions(double t);
  // Residual at cfg_ (into r_), trial bond states; with K: the tangent's free-free and free-
  // constrained parts (triplets into k_).
  void evaluate(std::span<const BondState> committed, double t, bool tangent);
  double residual_measure() const;
  // Newton from `base` (an equilibrium at t0) to t: cfg_, trial_ hold the result when true.
  bool solve(const State& base, double t0, double t, int max_iterations);
  bool factorize_tangent();  // of k_ff_ (with the regularisation)
  bool solve_linear(const Eigen::VectorXd& rhs_free, Eigen::VectorXd& du_free);
  void limit(Eigen::VectorXd& du) const;
  void commit(State& state, double t0, double t);
  // 0: none, 1: a first yield, 2: a bond beyond M_Rupt (from base to trial_).
  int event_in(std::span<const BondState> committed) const;
  // How far `states` are past the next event: the largest of |M| / M_Elast - 1 over the bonds
  // not yielded in `committed` and |M| / M_Rupt - 1 over the intact ones (>= 0 at an event).
  double event_distance(std::span<const BondState> states, std::span<const BondState> committed) const;
  // What a converged solve leaves behind: the bisection of an event keeps the one at its upper
  // bracket and puts it back at the end.
  struct Iterate {
    std::vector<Vec3> position;
    std::vector<Quat> orientation;
    std::vector<BondState> trial;
    Eigen::VectorXd r, du_total;
    std::vector<Vec3> force, torque, body_force, body_position;
    std::vector<double> contact_energy;
  };
  Iterate iterate() const;
  void restore(const Iterate& it);

  const CompiledScenario& sc_;
  const Model& m_;
  int dofs_ = 0;
  std::vector<int> free_of_;                   // dof -> free index, -1: constrained
  std::vector<int> free_dofs_;                 // free index -> dof
  std::vector<int> constrained_dofs_;          // dofs set by supports and motions
  std::vector<Pair> pairs_;
  double l_min_ = 1.0;                         // [m] shortest bond
  double l_mean_ = 1.0;                        // [m]
  double force_floor_ = 0.0;                   // [N] round-off of the stiffest spring
  State cfg_;                                  // the iterate
  std::vector<Vec3> saved_position_;           // before a Newton step (backtracking)
  std::vector<Quat> saved_orientation_;
  std::vector<BondState> trial_;
  std::vector<Vec3> force_, torque_;           // [N], [N·m]
  std::vector<Vec3> body_position_;            // [m] at the load being solved
  std::vector<Vec3> body_force_;               // [N] contact forces on the bodies
  std::vector<Touch> touches_;
  std::vector<double> contact_energy_;         // [J] per pair, stored
  Eigen::VectorXd r_;                          // residual (all dofs)
  Eigen::VectorXd du_total_;                   // increment from the base (all dofs)
  std::vector<Eigen::Triplet<double>> k_ff_, k_fc_;
  Eigen::VectorXd du_c_;                       // prescribed increment of the constrained dofs
  double force_scale_ = 0.0, torque_scale_ = 0.0;
  int iterations_ = 0;
  std::vector<Eigen::Triplet<double>> contact_triplets_;
  // The linear solver of the Newton steps, its symbolic analysis kept with the pattern it is for.
  Eigen::SparseMatrix<double> matrix_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  std::vector<int> pattern_outer_, pattern_inner_;
  bool analysed_ = false;
  bool factorized_ = false;  // lu_ holds a tangent (of an earlier iterate, maybe)
  std::vector<double> diagonal_;
};

}  // namespace stemdem
