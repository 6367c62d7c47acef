// The static solver: Newton iterations on the equilibrium at each load time (equilibrium.hpp).
#include "run/equilibrium.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <Eigen/SparseLU>

#include "core/error.hpp"
#include "physics/body.hpp"
#include "physics/contact_geometry.hpp"
#include "physics/contact_law.hpp"
#include "physics/tangent.hpp"

namespace stemdem {

namespace {

constexpr double kTolerance = 1e-9;    // of the force scale
constexpr int kMaxIterations = 50;     // per load step
constexpr int kMaxCuts = 10;           // halvings of a load step
constexpr double kEventTime = 1e-9;    // of the duration: bisection of an event
constexpr double kRegularisation = 1e-9;

// The elastic (loading) part of the normal law: force [N], stored energy [J]. The hysteretic law
// is taken on its loading branch: a static contact has no memory of deeper overlaps.
double normal_force_of(const ContactLaw& law, double delta, double r_eff) {
  if (law.normal == NormalLaw::Hertz)
    return 4.0 / 3.0 * law.effective_modulus * std::sqrt(r_eff) * delta * std::sqrt(delta);
  return law.stiffness * delta;
}
double normal_energy_of(const ContactLaw& law, double delta, double r_eff) {
  if (law.normal == NormalLaw::Hertz)
    return 8.0 / 15.0 * law.effective_modulus * std::sqrt(r_eff) * delta * delta * std::sqrt(delta);
  return 0.5 * law.stiffness * delta * delta;
}

// Where a segment [xi, xj] (a joint: xi = xj) is closest to a cylinder's axis [b0, b1] (a
// sphere: b0 = b1): the parameters on both, the overlap for the sum of the radii `reach` [m],
// the normal from the body to the segment.
struct TouchGeometry {
  double s = 0.0, t = 0.0;
  double overlap = 0.0;  // [m]
  double dist = 0.0;     // [m] between the axes
  Vec3 normal = Vec3::Zero();
};
TouchGeometry geometry_at(const Vec3& xi, const Vec3& xj, const Vec3& b0, const Vec3& b1,
                          double reach, double s, double t) {
  const Vec3 d = (xi + s * (xj - xi)) - (b0 + t * (b1 - b0));
  TouchGeometry g;
  g.s = s;
  g.t = t;
  g.dist = d.norm();
  g.overlap = reach - g.dist;
  if (g.dist > 0.0) g.normal = d / g.dist;
  return g;
}
TouchGeometry touch_geometry(const Vec3& xi, const Vec3& xj, const Vec3& b0, const Vec3& b1,
                             double reach) {
  const SegmentPair st = closest_between_segments(xi, xj, b0, b1);
  return geometry_at(xi, xj, b0, b1, reach, st.s, st.t);
}
// The same closest points with the clamping of the touch at (s_at, t_at) held (a parameter at an end of its
// segment stays there, a free one is the unclamped minimiser): a smooth function of the node
// positions, whose derivatives are the one-sided ones of the branch the touch is on. The
// distance is C1 across a change of branch but the weights are not, and a tangent averaged
// over both branches makes Newton converge only linearly near a joint.
TouchGeometry touch_geometry_on(const Vec3& xi, const Vec3& xj, const Vec3& b0, const Vec3& b1,
                                double reach, double s_at, double t_at) {
  const bool s_free = s_at > 0.0 && s_at < 1.0, t_free = t_at > 0.0 && t_at < 1.0;
  const Vec3 d1 = xj - xi, d2 = b1 - b0, r = xi - b0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), b = d1.dot(d2);
  const double c = d1.dot(r), f = d2.dot(r);
  double s = s_at, t = t_at;
  if (s_free && t_free) {
    const double denom = a * e - b * b;
    s = (b * f - c * e) / denom;
    t = (b * s + f) / e;
  } else if (s_free) {
    s = (b * t - c) / a;
  } else if (t_free) {
    t = (b * s + f) / e;
  }
  return geometry_at(xi, xj, b0, b1, reach, s, t);
}

BondEvent make_event(const Model& m, const State& s, BondIndex b, double moment) {
  const BondParams& bp = m.bonds[static_cast<std::size_t>(b)];
  BondEvent ev;
  ev.bond = b;
  ev.stem = m.node_stem[bp.node_i];
  ev.bond_in_stem = b - m.stems[static_cast<std::size_t>(ev.stem)].first_bond;
  ev.time = s.time;
  ev.position = 0.5 * (s.position[bp.node_i] + s.position[bp.node_j]);
  ev.moment = moment;
  return ev;
}

double bond_elastic_energy(const BondParams& b, const BondState& s) {
  if (s.bending.broken) return 0.0;
  double e = bending_energy(b.bending, s.bending);
  if (b.k_normal > 0.0) e += 0.5 * s.normal_force * s.normal_force / b.k_normal;
  if (b.k_shear > 0.0) e += 0.5 * s.shear_force.squaredNorm() / b.k_shear;
  if (b.k_twist > 0.0) e += 0.5 * s.twist_moment * s.twist_moment / b.k_twist;
  return e;
}

}  // namespace

LoadTimes static_load_times(const CompiledScenario& sc) {
  const double duration = sc.duration;
  const double h = sc.history_interval;
  std::vector<std::pair<double, char>> all;
  const auto rows = static_cast<std::int64_t>(std::floor(duration / h + 1e-9));
  for (std::int64_t k = 1; k <= rows; ++k) all.emplace_back(static_cast<double>(k) * h, 1);
  all.emplace_back(duration, 1);  // the last row of a run is its end
  auto breakpoints = [&](const PiecewiseLinear& f) {
    for (double t : f.times())
      if (t > 0.0 && t < duration) all.emplace_back(t, 0);
  };
  for (const PrescribedMotion& mo : sc.model.motions) breakpoints(mo.history);
  for (const PointLoad& l : sc.model.loads)
    if (l.ramped) breakpoints(l.ramp);
  for (const PiecewiseLinear& v : sc.model.body_velocity_histories) breakpoints(v);
  std::sort(all.begin(), all.end());
  LoadTimes out;
  const double merge = 1e-12 * duration;
  for (const auto& [t, row] : all) {
    if (!out.times.empty() && t - out.times.back() <= merge) {
      out.row.back() = static_cast<char>(out.row.back() | row);
      continue;
    }
    out.times.push_back(t);
    out.row.push_back(row);
  }
  return out;
}

EquilibriumSolver::EquilibriumSolver(const CompiledScenario& sc) : sc_(sc), m_(sc.model) {
  const int n = m_.node_count();
  dofs_ = kNodeDofs * n;
  free_of_.assign(static_cast<std::size_t>(dofs_), 0);
  for (const ConstrainedNode& c : m_.constrained_nodes)
    for (int d = 0; d < kDofCount; ++d)
      if (c.mask & (1u << d)) free_of_[static_cast<std::size_t>(kNodeDofs * c.node + d)] = -1;
  for (int k = 0; k < dofs_; ++k) {
    if (free_of_[static_cast<std::size_t>(k)] < 0) {
      constrained_dofs_.push_back(k);
      continue;
    }
    free_of_[static_cast<std::size_t>(k)] = static_cast<int>(free_dofs_.size());
    free_dofs_.push_back(k);
  }
  double k_max = 0.0, x_max = 0.0, l_sum = 0.0;
  l_min_ = std::numeric_limits<double>::infinity();
  for (const BondParams& b : m_.bonds) {
    k_max = std::max({k_max, b.k_normal, b.k_shear});
    l_min_ = std::min(l_min_, b.rest_length);
    l_sum += b.rest_length;
  }
  if (m_.bonds.empty()) l_min_ = 1.0;
  l_mean_ = m_.bonds.empty() ? 1.0 : l_sum / static_cast<double>(m_.bonds.size());
  for (const Vec3& x : m_.node_initial_position) x_max = std::max(x_max, x.cwiseAbs().maxCoeff());
  for (const ContactLaw& law : m_.contact_laws) k_max = std::max(k_max, law.stiffness);
  force_floor_ = 64.0 * std::numeric_limits<double>::epsilon() * k_max * std::max(x_max, l_mean_);
  for (int b = 0; b < m_.bond_count(); ++b) {
    const BondParams& bp = m_.bonds[static_cast<std::size_t>(b)];
    const std::int32_t stem_material =
        m_.stem_contact_material[static_cast<std::size_t>(m_.node_stem[bp.node_i])];
    for (int k = 0; k < m_.body_count(); ++k) {
      const BodyParams& body = m_.bodies[static_cast<std::size_t>(k)];
      if (body.shape != BodyShape::Cylinder && body.shape != BodyShape::Sphere) continue;
      const std::int32_t law = m_.law_between(body.material, stem_material);
      if (law >= 0) pairs_.push_back({b, k, law});
    }
  }
  contact_energy_.assign(pairs_.size(), 0.0);
  force_.assign(static_cast<std::size_t>(n), Vec3::Zero());
  torque_.assign(static_cast<std::size_t>(n), Vec3::Zero());
  body_position_.assign(m_.bodies.size(), Vec3::Zero());
  body_force_.assign(m_.bodies.size(), Vec3::Zero());
  trial_.resize(m_.bonds.size());
  r_.setZero(dofs_);
  du_total_.setZero(dofs_);
  du_c_.setZero(dofs_);
}

bool EquilibriumSolver::live_joint_after(std::span<const BondState> committed, BondIndex b) const {
  const auto k = static_cast<std::size_t>(b);
  return k + 1 < m_.bonds.size() && m_.bonds[k + 1].node_i == m_.bonds[k].node_j &&
         !committed[k + 1].bending.broken;
}

double EquilibriumSolver::prescribed(std::size_t ci, int d, double t) const {
  const std::int32_t motion = m_.constrained_nodes[ci].motion[d];
  return motion >= 0 ? m_.motions[static_cast<std::size_t>(motion)].displacement(t) : 0.0;
}

void EquilibriumSolver::body_positions(double t) {
  for (std::size_t k = 0; k < m_.bodies.size(); ++k)
    body_position_[k] = m_.body_initial_position[k] +
                        kinematic_displacement(m_.bodies[k], m_.body_velocity_histories, t);
}

void EquilibriumSolver::add_touch(std::size_t p, NodeIndex node_i, NodeIndex node_j, double sign,
                                  double radius) {
  const Pair& pair = pairs_[p];
  const BodyParams& body = m_.bodies[static_cast<std::size_t>(pair.body)];
  const Vec3& xb = body_position_[static_cast<std::size_t>(pair.body)];
  const Vec3 half = body.shape == BodyShape::Cylinder ? Vec3(0.5 * body.length * body.axis) : Vec3::Zero();
  const Vec3& xi = cfg_.position[node_i];
  const Vec3& xj = cfg_.position[node_j < 0 ? node_i : node_j];
  const double reach = radius + body.radius;
  const TouchGeometry g = touch_geometry(xi, xj, xb - half, xb + half, reach);
  // Touching to round-off: a stem laid on its supports starts with overlap 0, and its weight
  // needs their stiffness in the first iteration. An open contact stays out of the tangent (a
  // stiff spring that is not there would make Newton crawl).
  if (g.dist <= 0.0 || g.overlap <= -1e-12 * reach) return;
  touches_.push_back({p, node_i, node_j, sign, reach, xb - half, xb + half, g.s, g.t, g.overlap,
                      g.normal, radius * body.radius / reach});
}

void EquilibriumSolver::evaluate(std::span<const BondState> committed, double t, bool tangent) {
  std::fill(force_.begin(), force_.end(), Vec3::Zero());
  std::fill(torque_.begin(), torque_.end(), Vec3::Zero());
  bond_forces_at(m_, cfg_, committed, trial_, force_, torque_);
  force_scale_ = 0.0;
  torque_scale_ = 0.0;
  for (std::size_t k = 0; k < force_.size(); ++k) {
    force_scale_ = std::max(force_scale_, force_[k].cwiseAbs().maxCoeff());
    torque_scale_ = std::max(torque_scale_, torque_[k].cwiseAbs().maxCoeff());
  }
  for (std::size_t k = 0; k < force_.size(); ++k) {
    const Vec3 w = m_.node_mass[k] * m_.gravity;
    force_[k] += w;
    force_scale_ = std::max(force_scale_, w.cwiseAbs().maxCoeff());
  }
  for (const PointLoad& l : m_.loads) {
    const double f = l.factor(t);
    force_[static_cast<std::size_t>(l.node)] += f * l.force;
    torque_[static_cast<std::size_t>(l.node)] += f * l.moment;
    force_scale_ = std::max(force_scale_, (f * l.force).cwiseAbs().maxCoeff());
    torque_scale_ = std::max(torque_scale_, (f * l.moment).cwiseAbs().maxCoeff());
  }
  std::fill(body_force_.begin(), body_force_.end(), Vec3::Zero());
  contact_triplets_.clear();
  touches_.clear();
  std::fill(contact_energy_.begin(), contact_energy_.end(), 0.0);
  // The stem's surface is the union of its capsules: each segment's touch counts, and where two
  // live segments meet, their common sphere's touch is taken off once (inclusion-exclusion), so
  // that a body at a node is pushed once and the force is continuous as a touch leaves a joint.
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const Pair& pair = pairs_[p];
    const auto b = static_cast<std::size_t>(pair.bond);
    if (committed[b].bending.broken) continue;  // a broken segment is no collider (contact.cpp)
    const BondParams& bp = m_.bonds[b];
    add_touch(p, bp.node_i, bp.node_j, 1.0, bp.radius);
    if (live_joint_after(committed, pair.bond))
      add_touch(p, bp.node_j, -1, -1.0, std::min(bp.radius, m_.bonds[b + 1].radius));
  }
  for (const Touch& touch : touches_) {
    const Pair& pair = pairs_[touch.pair];
    const ContactLaw& law = m_.contact_laws[static_cast<std::size_t>(pair.law)];
    const Vec3& n = touch.normal;
    const bool joint = touch.node_j < 0;
    const double fn = touch.overlap > 0.0 ? normal_force_of(law, touch.overlap, touch.r_eff) : 0.0;
    const Vec3 f = touch.sign * fn * n;
    if (joint) {
      force_[touch.node_i] += f;
    } else {
      force_[touch.node_i] += (1.0 - touch.s) * f;
      force_[touch.node_j] += touch.s * f;
    }
    body_force_[static_cast<std::size_t>(pair.body)] -= f;
    force_scale_ = std::max(force_scale_, fn);
    if (touch.overlap > 0.0)
      contact_energy_[touch.pair] += touch.sign * normal_energy_of(law, touch.overlap, touch.r_eff);
    if (!tangent) continue;
    // K = -d f / d x: the normal stiffness along n, the turning of n and the sliding of the
    // touch along the segment (its weights), by central differences of the geometry (exact
    // functions of the node positions; the step 1e-6 of the reach keeps both errors ~1e-9).
    const double kn = normal_stiffness(law, std::max(touch.overlap, 1e-6 * touch.r_eff), touch.r_eff);
    const int count = joint ? 1 : 2;
    const NodeIndex nodes[2] = {touch.node_i, joint ? touch.node_i : touch.node_j};
    const double h = 1e-6 * touch.reach;
    for (int c = 0; c < count; ++c)
      for (int q = 0; q < 3; ++q) {
        Vec3 x[2] = {cfg_.position[nodes[0]], cfg_.position[nodes[1]]};
        x[c](q) += h;
        const TouchGeometry up = touch_geometry_on(x[0], x[1], touch.axis_a, touch.axis_b, touch.reach, touch.s, touch.t);
        x[c](q) -= 2.0 * h;
        const TouchGeometry down = touch_geometry_on(x[0], x[1], touch.axis_a, touch.axis_b, touch.reach, touch.s, touch.t);
        const double d_s = joint ? 0.0 : (up.s - down.s) / (2.0 * h);
        const double d_overlap = (up.overlap - down.overlap) / (2.0 * h);
        const Vec3 d_n = (up.normal - down.normal) / (2.0 * h);
        for (int a = 0; a < count; ++a) {
          const double w = joint ? 1.0 : (a == 0 ? 1.0 - touch.s : touch.s);
          const double d_w = a == 0 ? -d_s : d_s;
          const Vec3 df = touch.sign * (w * kn * d_overlap * n + w * fn * d_n + d_w * fn * n);
          for (int r = 0; r < 3; ++r)
            contact_triplets_.emplace_back(kNodeDofs * nodes[a] + r, kNodeDofs * nodes[c] + q, -df(r));
        }
      }
  }
  torque_scale_ = std::max(torque_scale_, force_scale_ * l_mean_);
  for (std::size_t k = 0; k < force_.size(); ++k) {
    r_.segment<3>(static_cast<Eigen::Index>(kNodeDofs * k)) = force_[k];
    r_.segment<3>(static_cast<Eigen::Index>(kNodeDofs * k + 3)) = torque_[k];
  }
  if (!tangent) return;
  k_ff_.clear();
  k_fc_.clear();
  const Eigen::SparseMatrix<double> kb = bond_tangent(m_, cfg_, committed);
  auto add = [&](int row, int col, double v) {
    const int fr = free_of_[static_cast<std::size_t>(row)];
    if (fr < 0) return;
    const int fc = free_of_[static_cast<std::size_t>(col)];
    if (fc >= 0)
      k_ff_.emplace_back(fr, fc, v);
    else
      k_fc_.emplace_back(fr, col, v);
  };
  for (int col = 0; col < kb.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(kb, col); it; ++it)
      add(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
  for (const Eigen::Triplet<double>& tr : contact_triplets_) add(tr.row(), tr.col(), tr.value());
}

// Largest free residual in units of its tolerance: <= 1 is converged.
double EquilibriumSolver::residual_measure() const {
  const double tol_f = std::max(kTolerance * force_scale_, force_floor_);
  const double tol_t = std::max(kTolerance * torque_scale_, force_floor_ * l_mean_);
  double worst = 0.0;
  for (int dof : free_dofs_) {
    const double r = std::abs(r_(dof));
    if (!std::isfinite(r)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, r / ((dof % kNodeDofs) < 3 ? tol_f : tol_t));
  }
  return worst;
}

bool EquilibriumSolver::factorize_tangent() {
  const auto nf = static_cast<Eigen::Index>(free_dofs_.size());
  if (nf == 0) return true;
  // The regularisation, eps of the largest diagonal term of each kind, as more triplets.
  diagonal_.assign(static_cast<std::size_t>(nf), 0.0);
  for (const Eigen::Triplet<double>& tr : k_ff_)
    if (tr.row() == tr.col()) diagonal_[static_cast<std::size_t>(tr.row())] += tr.value();
  double diag_t = 0.0, diag_r = 0.0;
  for (Eigen::Index i = 0; i < nf; ++i) {
    const double v = std::abs(diagonal_[static_cast<std::size_t>(i)]);
    double& largest = free_dofs_[static_cast<std::size_t>(i)] % kNodeDofs < 3 ? diag_t : diag_r;
    largest = std::max(largest, v);
  }
  const std::size_t assembled = k_ff_.size();
  for (Eigen::Index i = 0; i < nf; ++i) {
    const bool translation = free_dofs_[static_cast<std::size_t>(i)] % kNodeDofs < 3;
    const double scale = translation ? diag_t : diag_r;
    k_ff_.emplace_back(static_cast<int>(i), static_cast<int>(i),
                       kRegularisation * (scale > 0.0 ? scale : 1.0));
  }
  matrix_.resize(nf, nf);
  matrix_.setFromTriplets(k_ff_.begin(), k_ff_.end());
  k_ff_.resize(assembled);
  matrix_.makeCompressed();
  // The ordering and symbolic analysis are kept while the sparsity pattern is the same (the
  // bonds' blocks; contacts only add to them): a solve is then one numeric factorisation.
  const auto nnz = static_cast<std::size_t>(matrix_.nonZeros());
  const bool same_pattern =
      analysed_ && pattern_outer_.size() == static_cast<std::size_t>(nf) + 1 &&
      pattern_inner_.size() == nnz &&
      std::equal(pattern_outer_.begin(), pattern_outer_.end(), matrix_.outerIndexPtr()) &&
      std::equal(pattern_inner_.begin(), pattern_inner_.end(), matrix_.innerIndexPtr());
  if (!same_pattern) {
    lu_.analyzePattern(matrix_);
    pattern_outer_.assign(matrix_.outerIndexPtr(), matrix_.outerIndexPtr() + nf + 1);
    pattern_inner_.assign(matrix_.innerIndexPtr(), matrix_.innerIndexPtr() + nnz);
    analysed_ = true;
  }
  lu_.factorize(matrix_);
  factorized_ = lu_.info() == Eigen::Success;
  return factorized_;
}

bool EquilibriumSolver::solve_linear(const Eigen::VectorXd& rhs, Eigen::VectorXd& du) {
  if (free_dofs_.empty()) {
    du.resize(0);
    return true;
  }
  du = lu_.solve(rhs);
  return lu_.info() == Eigen::Success && du.allFinite();
}

// A Newton step moves no node by more than a tenth of the shortest bond, nor turns one by more
// than 0.1 rad: beyond that the tangent says nothing, and an unloaded mechanism cannot run away.
void EquilibriumSolver::limit(Eigen::VectorXd& du) const {
  double ratio = 1.0;
  for (int dof = 0; dof < dofs_; ++dof) {
    const double cap = (dof % kNodeDofs) < 3 ? 0.1 * l_min_ : 0.1;
    const double v = std::abs(du(dof));
    if (v > cap) ratio = std::min(ratio, cap / v);
  }
  if (ratio < 1.0) du *= ratio;
}

bool EquilibriumSolver::solve(const State& base, double t0, double t, int max_iterations) {
  cfg_.position = base.position;
  cfg_.orientation = base.orientation;
  body_positions(t);
  du_total_.setZero();
  du_c_.setZero();
  for (std::size_t ci = 0; ci < m_.constrained_nodes.size(); ++ci) {
    const ConstrainedNode& c = m_.constrained_nodes[ci];
    for (int d = 0; d < kDofCount; ++d)
      if (c.mask & (1u << d))
        du_c_(kNodeDofs * c.node + d) = prescribed(ci, d, t) - prescribed(ci, d, t0);
  }
  const auto nf = static_cast<Eigen::Index>(free_dofs_.size());
  Eigen::VectorXd rhs(nf), du_f, du(dofs_);
  // Predictor: the residual at the base with the new loads, the prescribed increments, and the
  // last factorised tangent (of the previous solve: the load steps are small; it is replaced
  // as soon as it stops contracting), or the tangent at the base when there is none.
  bool fresh = !factorized_;  // the factorised tangent is the one at the iterate
  evaluate(base.bonds, t, fresh);
  if (fresh && !factorize_tangent()) return false;
  for (Eigen::Index i = 0; i < nf; ++i) rhs(i) = r_(free_dofs_[static_cast<std::size_t>(i)]);
  for (const Eigen::Triplet<double>& tr : k_fc_) rhs(tr.row()) -= tr.value() * du_c_(tr.col());
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it <= max_iterations; ++it) {
    ++iterations_;
    if (!solve_linear(rhs, du_f)) return false;
    du.setZero();
    for (Eigen::Index i = 0; i < nf; ++i) du(free_dofs_[static_cast<std::size_t>(i)]) = du_f(i);
    limit(du);
    if (it == 0)
      for (int dof : constrained_dofs_) du(dof) = du_c_(dof);
    saved_position_ = cfg_.position;
    saved_orientation_ = cfg_.orientation;
    apply_increment(cfg_, du);
    evaluate(base.bonds, t, false);
    double measure = residual_measure();
    if (!fresh && measure > 0.5 * previous) {
      // The kept tangent no longer contracts: back to the iterate, a new tangent there.
      cfg_.position = saved_position_;
      cfg_.orientation = saved_orientation_;
      evaluate(base.bonds, t, true);
      if (!factorize_tangent()) return false;
      fresh = true;
      for (Eigen::Index i = 0; i < nf; ++i) rhs(i) = r_(free_dofs_[static_cast<std::size_t>(i)]);
      continue;
    }
    // Backtracking: a full step that raises the residual (a contact changing segment at a joint,
    // the trilinear law changing branch) is halved, a few times at most, the prescribed part kept.
    for (int tries = 0; it > 0 && measure > previous && tries < 6; ++tries) {
      du *= 0.5;
      cfg_.position = saved_position_;
      cfg_.orientation = saved_orientation_;
      apply_increment(cfg_, du);
      evaluate(base.bonds, t, false);
      measure = residual_measure();
    }
    du_total_ += du;
    if (measure <= 1.0) return true;
    // Modified Newton: a step that cut the residual tenfold keeps its tangent (one back-
    // substitution per iteration instead of a tangent and a factorisation); one that did not
    // gets a new tangent at the new iterate.
    const bool contracting = measure < 0.1 * previous;
    previous = measure;
    if (contracting) {
      fresh = false;
    } else {
      evaluate(base.bonds, t, true);
      if (!factorize_tangent()) return false;
      fresh = true;
    }
    for (Eigen::Index i = 0; i < nf; ++i) rhs(i) = r_(free_dofs_[static_cast<std::size_t>(i)]);
  }
  return false;
}

int EquilibriumSolver::event_in(std::span<const BondState> committed) const {
  int event = 0;
  for (std::size_t b = 0; b < trial_.size(); ++b) {
    if (committed[b].bending.broken) continue;
    if (trial_[b].bending.moment.norm() >= m_.bonds[b].bending.m_rupt) return 2;
    if (trial_[b].bending.yielded && !committed[b].bending.yielded) event = 1;
  }
  return event;
}

double EquilibriumSolver::event_distance(std::span<const BondState> states,
                                         std::span<const BondState> committed) const {
  double g = -std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < states.size(); ++b) {
    if (committed[b].bending.broken) continue;
    const TrilinearParams& p = m_.bonds[b].bending;
    const double moment = states[b].bending.moment.norm();
    if (!committed[b].bending.yielded && p.m_elast > 0.0) g = std::max(g, moment / p.m_elast - 1.0);
    if (p.m_rupt > 0.0) g = std::max(g, moment / p.m_rupt - 1.0);
  }
  return g;
}

EquilibriumSolver::Iterate EquilibriumSolver::iterate() const {
  return {cfg_.position, cfg_.orientation, trial_, r_, du_total_, force_, torque_, body_force_,
          body_position_, contact_energy_};
}

void EquilibriumSolver::restore(const Iterate& it) {
  cfg_.position = it.position;
  cfg_.orientation = it.orientation;
  trial_ = it.trial;
  r_ = it.r;
  du_total_ = it.du_total;
  force_ = it.force;
  torque_ = it.torque;
  body_force_ = it.body_force;
  body_position_ = it.body_position;
  contact_energy_ = it.contact_energy;
}

void EquilibriumSolver::commit(State& s, double t0, double t) {
  EnergyLedger& e = s.energy;
  for (std::size_t ci = 0; ci < m_.constrained_nodes.size(); ++ci) {
    const ConstrainedNode& c = m_.constrained_nodes[ci];
    const auto n = static_cast<std::size_t>(c.node);
    Vec3 rf = Vec3::Zero(), rt = Vec3::Zero();
    for (int d = 0; d < 3; ++d) {
      if (c.mask & (1u << d)) rf(d) = -r_(kNodeDofs * c.node + d);
      if (c.mask & (1u << (3 + d))) rt(d) = -r_(kNodeDofs * c.node + 3 + d);
    }
    (void)n;
    for (int d = 0; d < 3; ++d) {
      if (c.mask & (1u << d))
        e.work_prescribed += 0.5 * (s.reaction_force[ci](d) + rf(d)) *
                             (prescribed(ci, d, t) - prescribed(ci, d, t0));
      if (c.mask & (1u << (3 + d)))
        e.work_prescribed += 0.5 * (s.reaction_torque[ci](d) + rt(d)) *
                             (prescribed(ci, 3 + d, t) - prescribed(ci, 3 + d, t0));
    }
    s.reaction_force[ci] = rf;
    s.reaction_torque[ci] = rt;
  }
  for (std::size_t l = 0; l < m_.loads.size(); ++l) {
    const PointLoad& load = m_.loads[l];
    const double f = load.factor(t);
    const Vec3 fn = f * load.force, mn = f * load.moment;
    const auto k = static_cast<Eigen::Index>(kNodeDofs * load.node);
    e.work_external_loads += 0.5 * (s.load_force[l] + fn).dot(du_total_.segment<3>(k)) +
                             0.5 * (s.load_moment[l] + mn).dot(du_total_.segment<3>(k + 3));
    s.load_force[l] = fn;
    s.load_moment[l] = mn;
  }
  for (std::size_t k = 0; k < m_.bodies.size(); ++k) {
    e.work_prescribed -=
        0.5 * (s.body_contact_force[k] + body_force_[k]).dot(body_position_[k] - s.body_position[k]);
    s.body_position[k] = body_position_[k];
    s.body_contact_force[k] = body_force_[k];
    s.body_force[k] = body_force_[k];
    for (int d = 0; d < 3; ++d) {
      const std::int32_t h = m_.bodies[k].velocity_history[d];
      s.body_velocity[k](d) = h >= 0 ? m_.body_velocity_histories[static_cast<std::size_t>(h)](t) : 0.0;
    }
  }
  s.position = cfg_.position;
  s.orientation = cfg_.orientation;
  s.force = force_;
  s.torque = torque_;
  s.time = t;
  double normal = 0.0, shear = 0.0, twist = 0.0, bending = 0.0, plastic = 0.0;
  for (std::size_t b = 0; b < trial_.size(); ++b) {
    const bool broken = s.bonds[b].bending.broken;
    if (!broken) {
      const double broken_time = s.bonds[b].broken_time;
      s.bonds[b] = trial_[b];
      s.bonds[b].broken_time = broken_time;
    }
    const BondState& bs = s.bonds[b];
    const BondParams& bp = m_.bonds[b];
    plastic += bs.bending.plastic_work;
    if (broken) continue;
    if (bp.k_normal > 0.0) normal += 0.5 * bs.normal_force * bs.normal_force / bp.k_normal;
    if (bp.k_shear > 0.0) shear += 0.5 * bs.shear_force.squaredNorm() / bp.k_shear;
    if (bp.k_twist > 0.0) twist += 0.5 * bs.twist_moment * bs.twist_moment / bp.k_twist;
    bending += bending_energy(bp.bending, bs.bending);
  }
  e.elastic_normal = normal;
  e.elastic_shear = shear;
  e.elastic_twist = twist;
  e.elastic_bending = bending;
  e.plastic_work = plastic;
  double contact = 0.0;
  for (double c : contact_energy_) contact += c;
  e.contact_elastic = contact;
  double gravity = 0.0;
  for (std::size_t k = 0; k < s.position.size(); ++k)
    gravity += m_.node_mass[k] * m_.gravity.dot(s.position[k] - m_.node_initial_position[k]);
  e.work_gravity = gravity;
}

void EquilibriumSolver::start(State& s) {
  if (cfg_.position.empty()) cfg_ = s;
  if (!solve(s, s.time, s.time, 4 * kMaxIterations))
    throw SimulationError(fmt::format(
        "the static solver found no equilibrium at the start (t = {:.9g} s) under the weights and "
        "the loads then: the residual is {:.3g} N (tolerance {:.3g} N). Is a stem unsupported?",
        s.time, r_.cwiseAbs().maxCoeff(), std::max(kTolerance * force_scale_, force_floor_)));
  std::vector<BondIndex> yielded;
  for (std::size_t b = 0; b < trial_.size(); ++b)
    if (trial_[b].bending.yielded && !s.bonds[b].bending.yielded) yielded.push_back(static_cast<BondIndex>(b));
  commit(s, s.time, s.time);
  for (BondIndex b : yielded)
    s.yields.push_back(make_event(m_, s, b, m_.bonds[static_cast<std::size_t>(b)].bending.m_elast));
  // The loads present at the start act at once: the ledger starts from this equilibrium.
  s.initial_energy = s.energy.stored() + s.energy.dissipated() - s.energy.work_in();
}

std::string EquilibriumSolver::advance(State& s, double t,
                                       const std::function<void(const State&)>& on_event) {
  if (cfg_.position.empty()) cfg_ = s;  // the arrays evaluate_bond reads besides the positions
  const double t_resolution = kEventTime * sc_.duration;
  while (t - s.time > 1e-12 * sc_.duration) {
    const double t0 = s.time;
    double t_try = t;
    int cuts = 0;
    while (!solve(s, t0, t_try, kMaxIterations)) {
      if (++cuts > kMaxCuts)
        throw SimulationError(fmt::format(
            "the static solver found no equilibrium at t = {:.9g} s (from the one at t = {:.9g} s, "
            "the load step halved {} times): the residual is {:.3g} N after {} Newton iterations "
            "(tolerance {:.3g} N). A load beyond what the structure can carry, or a mechanism "
            "(an unsupported stem) that is loaded?",
            t_try, t0, kMaxCuts, r_.cwiseAbs().maxCoeff(), kMaxIterations,
            std::max(kTolerance * force_scale_, force_floor_)));
      t_try = t0 + 0.5 * (t_try - t0);
    }
    int event = event_in(s.bonds);
    if (event != 0) {
      // The load time of the first event, bracketed [lo, hi] (no event at lo, one at hi), by
      // regula falsi on the event distance with the Illinois halving (bisection when the
      // secant leaves the bracket): a few solves instead of the thirty of a bisection to
      // 1e-9 of the duration; it stops when the bracket is that narrow or the equilibrium at
      // hi is past its event by 1e-12 of the moment.
      Iterate upper = iterate();
      double lo = t0, hi = t_try;
      double g_lo = event_distance(s.bonds, s.bonds), g_hi = event_distance(trial_, s.bonds);
      int kept = 0;  // +1: hi moved last, -1: lo moved last
      while (hi - lo > t_resolution && g_hi > 1e-12) {
        double mid = g_hi > g_lo ? hi - g_hi * (hi - lo) / (g_hi - g_lo) : 0.5 * (lo + hi);
        if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
        if (!solve(s, t0, mid, kMaxIterations)) {
          lo = mid;  // cannot happen below an equilibrium that was found; keep the bracket
          continue;
        }
        const int e_mid = event_in(s.bonds);
        const double g_mid = event_distance(trial_, s.bonds);
        if (e_mid != 0) {
          hi = mid;
          g_hi = std::max(g_mid, 0.0);
          event = e_mid;
          upper = iterate();
          if (kept == 1) g_lo *= 0.5;
          kept = 1;
        } else {
          lo = mid;
          g_lo = std::min(g_mid, 0.0);
          if (kept == -1) g_hi *= 0.5;
          kept = -1;
        }
      }
      restore(upper);
      t_try = hi;
    }
    // Which bonds yield and fail here (before commit overwrites the committed states).
    std::vector<BondIndex> yielded, failed;
    if (event != 0)
      for (std::size_t b = 0; b < trial_.size(); ++b) {
        if (s.bonds[b].bending.broken) continue;
        if (trial_[b].bending.yielded && !s.bonds[b].bending.yielded)
          yielded.push_back(static_cast<BondIndex>(b));
        if (trial_[b].bending.moment.norm() >= m_.bonds[b].bending.m_rupt)
          failed.push_back(static_cast<BondIndex>(b));
      }
    commit(s, t0, t_try);
    for (BondIndex b : yielded) s.yields.push_back(make_event(m_, s, b, m_.bonds[static_cast<std::size_t>(b)].bending.m_elast));
    if (failed.empty()) {
      if (event != 0) on_event(s);
      continue;
    }
    on_event(s);  // the peak: the last equilibrium with every bond intact
    const double imbalance_before =
        s.energy.stored() + s.energy.dissipated() - s.initial_energy - s.energy.work_in();
    for (BondIndex b : failed) {
      BondState& bs = s.bonds[static_cast<std::size_t>(b)];
      const BondParams& bp = m_.bonds[static_cast<std::size_t>(b)];
      s.energy.fracture_released += bond_elastic_energy(bp, bs);
      bs.bending.broken = true;
      bs.bending.moment.setZero();
      bs.broken_time = s.time;
      bs.normal_force = 0.0;
      bs.shear_force.setZero();
      bs.twist_moment = 0.0;
      s.failures.push_back(make_event(m_, s, b, bp.bending.m_rupt));
    }
    // The equilibrium at the same load without the failed bonds (whose stiffness the kept
    // tangent still has).
    factorized_ = false;
    if (!solve(s, s.time, s.time, 4 * kMaxIterations)) {
      std::string names;
      for (BondIndex b : failed)
        names += fmt::format("{}{}", names.empty() ? "" : ", ", b);
      return fmt::format("no equilibrium after the failure of bond {} at t = {:.9g} s", names, s.time);
    }
    commit(s, s.time, s.time);
    // What the jump between the two equilibria lost (a dynamic run would see it vibrate away) is
    // released by the failure: the balance holds across it.
    const double imbalance_after =
        s.energy.stored() + s.energy.dissipated() - s.initial_energy - s.energy.work_in();
    s.energy.fracture_released += imbalance_before - imbalance_after;
  }
  return {};
}

}  // namespace stemdem
