#include "calibration/calibrate.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <nlopt.hpp>

#include "core/error.hpp"

namespace stemdem {

namespace {

// J of a parameter set that does not simulate (an unstable run): worse than any real fit.
constexpr double kFailedObjective = 1e3;

double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

constexpr int kPrimes[kParamCount] = {2, 3, 5, 7, 11, 13, 17, 19, 23};

// The fitted parameters as a point u of the unit cube, and back.
class Encoding {
 public:
  Encoding(std::vector<Param> fitted, const ParamValues& base, const ParamValues& lower,
           const ParamValues& upper)
      : fitted_(std::move(fitted)), base_(base), lower_(lower), upper_(upper) {}

  std::size_t size() const { return fitted_.size(); }
  const std::vector<Param>& fitted() const { return fitted_; }

  ParamValues decode(const std::vector<double>& u) const {
    ParamValues p = base_;
    // MOR before sigma_el, which is searched as a fraction of it.
    for (std::size_t i = 0; i < fitted_.size(); ++i)
      if (fitted_[i] != Param::ElasticLimit) p[fitted_[i]] = value(fitted_[i], u[i]);
    for (std::size_t i = 0; i < fitted_.size(); ++i)
      if (fitted_[i] == Param::ElasticLimit)
        p[Param::ElasticLimit] = value(Param::ElasticLimit, u[i]) * p[Param::ModulusOfRupture];
    return p;
  }

  std::vector<double> encode(const ParamValues& p) const {
    std::vector<double> u(fitted_.size());
    for (std::size_t i = 0; i < fitted_.size(); ++i) {
      const Param q = fitted_[i];
      const double v = q == Param::ElasticLimit ? p[q] / p[Param::ModulusOfRupture] : p[q];
      const double lo = lower_[q], hi = upper_[q];
      const double x = param_info(q).log_scale && q != Param::ElasticLimit
                           ? std::log(v / lo) / std::log(hi / lo)
                           : (v - lo) / (hi - lo);
      u[i] = std::clamp(x, 0.0, 1.0);
    }
    return u;
  }

 private:
  double value(Param q, double x) const {
    const double lo = lower_[q], hi = upper_[q];
    if (param_info(q).log_scale && q != Param::ElasticLimit) return lo * std::pow(hi / lo, x);
    return lo + x * (hi - lo);
  }

  std::vector<Param> fitted_;
  ParamValues base_, lower_, upper_;
};

// The experiments of a calibration and the evaluations of parameter sets on them.
class Problem {
 public:
  Problem(std::vector<PreparedExperiment> prepared, const CalibrationOptions& options)
      : prepared_(std::move(prepared)), options_(options) {
    for (const PreparedExperiment& e : prepared_) total_weight_ += e.experiment.weight;
  }

  // What an evaluation of a parameter set gives. Thread-safe. before_failure: the stems cannot
  // break and the curves are compared up to their measured failures; then also
  //   failure_stress: the weighted mean over the experiments that broke of the largest bending
  //     stress of the unbreakable stem at the measured failure (impacts divided by the
  //     strain-rate factor): the MOR that makes the simulated stems break there (-1: none);
  //   failure_spread: its standard deviation from where in its sample interval each measured
  //     failure lies (uniform over the interval, at the stress rate of the history there).
  struct Evaluation {
    double objective = 0.0;           // J
    std::vector<double> residuals;    // when asked for; empty if the run failed
    double failure_stress = -1.0;     // [Pa]
    double failure_spread = 0.0;      // [Pa]
  };

  bool stop_requested() const { return options_.stop_requested && *options_.stop_requested != 0; }

  Evaluation evaluate(const ParamValues& p, bool before_failure, bool with_residuals) {
    if (stop_requested()) throw CalibrationInterrupted();
    Evaluation out;
    double stress_sum = 0.0, stress_weight = 0.0, spread_sum = 0.0;
    try {
      for (const PreparedExperiment& e : prepared_) {
        const SimulatedCurve curve = simulate(e, p, /*allow_failure=*/!before_failure);
        const double until = before_failure ? e.intact_until : -1.0;
        const Misfit m = misfit(e, curve, until);
        out.objective += e.experiment.weight / total_weight_ * m.value * m.value;
        if (with_residuals) append_residuals(e, curve, total_weight_, out.residuals, until);
        if (!before_failure || e.measured_failure_time < 0.0) continue;
        const double factor = e.experiment.kind == ExperimentKind::Impact ? p[Param::StrainRateFactor] : 1.0;
        double stress = 0.0, rate = 0.0;  // [Pa], [Pa/s]
        for (std::size_t k = 0; k < curve.time.size() && curve.time[k] <= e.measured_failure_time; ++k) {
          stress = std::max(stress, curve.max_stress[k]);
          if (k + 1 < curve.time.size())
            rate = std::abs(curve.max_stress[k + 1] - curve.max_stress[k]) / (curve.time[k + 1] - curve.time[k]);
        }
        const double w = e.experiment.weight;
        const double spread = rate * 2.0 * (e.measured_failure_time - e.intact_until) / std::sqrt(12.0);
        stress_sum += w * stress / factor;
        spread_sum += w * w * spread * spread / (factor * factor);
        stress_weight += w;
      }
    } catch (const SimulationError&) {
      out.objective = kFailedObjective;
      out.residuals.clear();
      stress_weight = 0.0;
    }
    if (stress_weight > 0.0) {
      out.failure_stress = stress_sum / stress_weight;
      out.failure_spread = std::sqrt(spread_sum) / stress_weight;
    }
    const int n = ++evaluations_;
    {
      const std::lock_guard lock(mutex_);
      best_ = std::min(best_, out.objective);
      if (options_.on_progress) options_.on_progress(n, best_);
    }
    return out;
  }

  double objective(const ParamValues& p, bool before_failure = false) {
    return evaluate(p, before_failure, /*with_residuals=*/false).objective;
  }

  int evaluations() const { return evaluations_; }
  const std::vector<PreparedExperiment>& prepared() const { return prepared_; }

 private:
  std::vector<PreparedExperiment> prepared_;
  const CalibrationOptions& options_;
  double total_weight_ = 0.0;
  std::atomic<int> evaluations_ = 0;
  std::mutex mutex_;
  double best_ = std::numeric_limits<double>::infinity();
};

// Runs body(i) for i in [0, n) on `threads` threads; the first exception is rethrown after all
// have finished.
template <typename Body>
void parallel_for(int n, int threads, Body&& body) {
  std::exception_ptr error;
  std::mutex error_mutex;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      body(i);
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

struct LocalResult {
  std::vector<double> u;
  double objective = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

LocalResult local_search(Problem& problem, const Encoding& encoding, std::vector<double> u0,
                         double objective0, int max_evaluations, bool before_failure,
                         double initial_step) {
  LocalResult best{u0, objective0};
  const std::size_t n = encoding.size();
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  struct Context {
    Problem* problem;
    const Encoding* encoding;
    LocalResult* best;
    bool before_failure;
  } context{&problem, &encoding, &best, before_failure};
  opt.set_min_objective(
      [](const std::vector<double>& u, std::vector<double>& /*gradient*/, void* data) {
        auto* c = static_cast<Context*>(data);
        const double j = c->problem->objective(c->encoding->decode(u), c->before_failure);
        if (j < c->best->objective) *c->best = {u, j};
        return j;
      },
      &context);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_abs(5e-4);
  opt.set_ftol_rel(1e-6);
  opt.set_initial_step(std::vector<double>(n, initial_step));
  std::vector<double> x = u0;
  double f = objective0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a roundoff-limited stop
  }                                   // still leaves the best point seen, kept in `best`
  // NLopt turns an exception of the objective into a stop of its own, caught above.
  if (problem.stop_requested()) throw CalibrationInterrupted();
  best.evaluations = opt.get_numevals();
  return best;
}

// The step of the central differences of parameter q at value v [SI].
double difference_step(Param q, double v) {
  const double relative = 0.01 * std::abs(v);
  switch (q) {
    case Param::AlphaNl:
    case Param::DampingRatio:
      return std::max(relative, 0.005);
    default:
      return relative > 0.0 ? relative : 1e-3;
  }
}

}  // namespace

std::vector<Param> default_fitted_parameters(const std::vector<ExperimentSpec>& experiments,
                                             const CalibrationOptions& options) {
  bool quasi_static = false, impact = false;
  for (const ExperimentSpec& e : experiments)
    (e.kind == ExperimentKind::Impact ? impact : quasi_static) = true;
  std::vector<Param> fitted = {Param::YoungsModulus, Param::ElasticLimit, Param::ModulusOfRupture,
                               Param::AlphaNl, Param::AlphaUnld};
  if (impact) {
    fitted.push_back(Param::DampingRatio);
    fitted.push_back(Param::ContactStiffness);
    fitted.push_back(Param::ContactRestitution);
  }
  if (options.fit_strain_rate_factor) {
    if (!(impact && quasi_static))
      throw InputError({}, "--strain-rate-factor",
                       "the strain-rate factor of impacts is fitted from quasi-static and impact "
                       "experiments together; give both kinds");
    fitted.push_back(Param::StrainRateFactor);
  }
  std::vector<Param> out;
  for (const Param q : fitted) {
    const bool held = std::any_of(options.fixed.begin(), options.fixed.end(),
                                  [q](const auto& f) { return f.first == q; });
    if (!held) out.push_back(q);
  }
  return out;
}

std::vector<std::string> literature_warnings(const ParamValues& p) {
  std::vector<std::string> out;
  const double moe = p[Param::YoungsModulus], mor = p[Param::ModulusOfRupture];
  if (moe < kLiteratureMoeLow || moe > kLiteratureMoeHigh)
    out.push_back(fmt::format(
        "MOE = {:.3g} GPa is outside the range of fresh conifer stems, {:.1f}-{:.1f} GPa "
        "(Lundstrom et al. 2008)",
        1e-9 * moe, 1e-9 * kLiteratureMoeLow, 1e-9 * kLiteratureMoeHigh));
  if (mor < kLiteratureMorLow || mor > kLiteratureMorHigh)
    out.push_back(fmt::format(
        "MOR = {:.3g} MPa is outside the range of fresh conifer stems, {:.0f}-{:.0f} MPa "
        "(Lundstrom et al. 2008)",
        1e-6 * mor, 1e-6 * kLiteratureMorLow, 1e-6 * kLiteratureMorHigh));
  return out;
}

CalibrationResult calibrate(const std::vector<ExperimentSpec>& experiments,
                            const CalibrationOptions& options) {
  if (experiments.empty()) throw InputError({}, "", "no experiment to calibrate on");
  const auto wall_start = std::chrono::steady_clock::now();
  CalibrationResult result;
  result.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  result.fitted = default_fitted_parameters(experiments, options);
  if (result.fitted.empty())
    throw InputError({}, "--fix", "every parameter is held: nothing to fit");

  // 1. The start and the bounds.
  result.start = start_parameters(experiments, &result.notes);
  for (const auto& [q, v] : options.fixed) result.start[q] = v;
  if (!(result.start[Param::ElasticLimit] < result.start[Param::ModulusOfRupture]))
    result.start[Param::ElasticLimit] = 0.6 * result.start[Param::ModulusOfRupture];
  for (const ParamInfo& info : param_table()) {
    const Param q = info.param;
    const Bounds b = search_bounds(q, result.start);
    result.lower[q] = b.lower;
    result.upper[q] = b.upper;
  }
  // A held sigma_el bounds MOR from below (a held MOR needs nothing: sigma_el is searched as a
  // fraction of it below 0.95).
  for (const auto& [q, v] : options.fixed) {
    if (q == Param::ElasticLimit)
      result.lower[Param::ModulusOfRupture] = std::max(result.lower[Param::ModulusOfRupture], 1.05 * v);
  }
  std::vector<PreparedExperiment> prepared;
  for (const ExperimentSpec& e : experiments)
    prepared.push_back(prepare_experiment(e, result.start, options.simulation));
  Problem problem(std::move(prepared), options);
  // Impacts alone are cheap to simulate but have more local minima: a wider search.
  const bool impact = std::all_of(experiments.begin(), experiments.end(), [](const ExperimentSpec& e) {
    return e.kind == ExperimentKind::Impact;
  });
  const int starts = options.starts > 0 ? options.starts : (impact ? 16 : 2);
  const int max_evaluations = options.max_evaluations > 0 ? options.max_evaluations : (impact ? 300 : 120);
  const bool mor_fitted =
      std::find(result.fitted.begin(), result.fitted.end(), Param::ModulusOfRupture) != result.fitted.end();

  // 2. Before the failures: every fitted parameter but MOR, on unbreakable stems (the response
  // before a failure does not depend on MOR). Screening around the start, then local searches.
  std::vector<Param> before;
  for (const Param q : result.fitted)
    if (q != Param::ModulusOfRupture) before.push_back(q);
  ParamValues current = result.start;
  if (!before.empty()) {
    const Encoding encoding(before, current, result.lower, result.upper);
    const std::size_t n = encoding.size();
    const int screening = options.screening_points > 0 ? options.screening_points
                                                       : (impact ? 50 : 4) * static_cast<int>(n);
    const double box = impact ? 1.0 : 0.5;  // width, in the unit cube
    std::vector<std::vector<double>> candidates = {encoding.encode(current)};
    for (int i = 1; i <= screening; ++i) {
      std::vector<double> u = candidates.front();
      for (std::size_t d = 0; d < n; ++d)
        u[d] = impact ? halton(i, kPrimes[d])
                      : std::clamp(u[d] + box * (halton(i, kPrimes[d]) - 0.5), 0.0, 1.0);
      candidates.push_back(u);
    }
    std::vector<double> screened(candidates.size());
    parallel_for(static_cast<int>(candidates.size()), result.threads, [&](int i) {
      screened[static_cast<std::size_t>(i)] =
          problem.objective(encoding.decode(candidates[static_cast<std::size_t>(i)]), true);
    });
    std::vector<std::size_t> order(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return screened[a] < screened[b]; });
    std::vector<std::size_t> chosen;
    for (const std::size_t i : order) {
      if (static_cast<int>(chosen.size()) >= starts) break;
      const bool distinct = std::all_of(chosen.begin(), chosen.end(), [&](std::size_t c) {
        double d = 0.0;
        for (std::size_t k = 0; k < n; ++k) d = std::max(d, std::abs(candidates[i][k] - candidates[c][k]));
        return d > 0.05;
      });
      if (distinct) chosen.push_back(i);
    }
    result.notes.push_back(fmt::format(
        "before failure: screening of {} points, best J = {:.4g}; local searches from the {} best",
        candidates.size(), screened[order.front()], chosen.size()));
    std::vector<LocalResult> local(chosen.size());
    parallel_for(static_cast<int>(chosen.size()), result.threads, [&](int i) {
      const std::size_t c = chosen[static_cast<std::size_t>(i)];
      local[static_cast<std::size_t>(i)] = local_search(problem, encoding, candidates[c], screened[c],
                                                        max_evaluations, true, 0.05);
    });
    std::size_t best = 0;
    for (std::size_t i = 1; i < local.size(); ++i)
      if (local[i].objective < local[best].objective) best = i;
    for (std::size_t i = 0; i < local.size(); ++i)
      result.notes.push_back(fmt::format("before failure: local search {}: J = {:.6g} after {} simulations{}",
                                         i + 1, local[i].objective, local[i].evaluations,
                                         i == best ? " (best)" : ""));
    current = encoding.decode(local[best].u);
  }

  // 3. MOR: the largest bending stress of the unbreakable stem at the measured failure.
  if (mor_fitted) {
    const double stress = problem.evaluate(current, true, false).failure_stress;
    if (stress > 0.0) {
      current[Param::ModulusOfRupture] = std::clamp(stress, result.lower[Param::ModulusOfRupture],
                                                    result.upper[Param::ModulusOfRupture]);
      result.notes.push_back(fmt::format(
          "MOR: the largest bending stress at the measured failure(s), {:.4g} MPa", 1e-6 * stress));
    } else {
      result.warnings.push_back("no stem broke in these curves: MOR is not determined (kept at its start)");
    }
    if (!(current[Param::ElasticLimit] < current[Param::ModulusOfRupture]))
      current[Param::ElasticLimit] = 0.95 * current[Param::ModulusOfRupture];
  }

  // 4. The whole curves, stems breaking, at that point. (A further joint search of all the
  // parameters on the whole curves does not move it: before the failures the curves are those
  // of step 2, and step 3 puts the failures where they were measured.)
  const Encoding encoding(result.fitted, current, result.lower, result.upper);
  const std::size_t n = encoding.size();
  result.best = current;
  double total_weight = 0.0;
  for (const PreparedExperiment& e : problem.prepared()) {
    ExperimentFit fit;
    fit.prepared = e;
    fit.curve = simulate(e, result.best);
    fit.misfit = misfit(e, fit.curve);
    result.objective += e.experiment.weight * fit.misfit.value * fit.misfit.value;
    total_weight += e.experiment.weight;
    result.fits.push_back(std::move(fit));
  }
  result.objective /= total_weight;
  result.notes.push_back(fmt::format("whole curves: J = {:.6g}", result.objective));

  // 5. Uncertainty (docs/calibration.md): the parameters of the response before failure from the
  // Jacobian of its residuals (central differences, in parallel); MOR from those through the
  // failure stress, plus the resolution of the measured failure.
  for (int i = 0; i < kParamCount; ++i) result.standard_error.v[static_cast<std::size_t>(i)] = 0.0;
  result.correlation.assign(n, std::vector<double>(n, 0.0));
  const auto at_best = problem.evaluate(result.best, true, true);
  const std::vector<double>& r0 = at_best.residuals;
  const std::size_t nb = before.size();
  std::vector<std::vector<double>> shifted(2 * nb);
  std::vector<double> shifted_stress(2 * nb, -1.0), steps(nb);
  for (std::size_t i = 0; i < nb; ++i) steps[i] = difference_step(before[i], result.best[before[i]]);
  parallel_for(static_cast<int>(2 * nb), result.threads, [&](int k) {
    const auto i = static_cast<std::size_t>(k) / 2;
    ParamValues p = result.best;
    p[before[i]] += (k % 2 == 0 ? 1.0 : -1.0) * steps[i];
    auto shifted_at = problem.evaluate(p, true, true);
    shifted[static_cast<std::size_t>(k)] = std::move(shifted_at.residuals);
    shifted_stress[static_cast<std::size_t>(k)] = shifted_at.failure_stress;
  });
  const std::size_t m = r0.size();
  std::size_t samples = 0;  // measured samples compared: the independent data
  for (const PreparedExperiment& e : problem.prepared())
    for (const double t : e.sample_time) samples += t <= e.intact_until ? 1 : 0;
  bool jacobian_ok = m > 0 && samples > nb;
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(nb));
  Eigen::VectorXd stress_gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nb));
  for (std::size_t i = 0; i < nb && jacobian_ok; ++i) {
    const auto& plus = shifted[2 * i];
    const auto& minus = shifted[2 * i + 1];
    if (plus.size() != m || minus.size() != m) {
      jacobian_ok = false;
      break;
    }
    for (std::size_t j = 0; j < m; ++j)
      jacobian(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = (plus[j] - minus[j]) / (2.0 * steps[i]);
    stress_gradient(static_cast<Eigen::Index>(i)) = (shifted_stress[2 * i] - shifted_stress[2 * i + 1]) / (2.0 * steps[i]);
  }
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(nb));
  std::vector<bool> undetermined(nb, false);
  if (jacobian_ok && nb > 0) {
    double rss = 0.0;
    for (const double r : r0) rss += r * r;
    // The comparison points interpolate the samples: the noise variance of a sample is about
    // 1.5 times the mean square of the interpolated residual, and there are `samples`
    // independent data.
    const double s2 = 1.5 * rss / static_cast<double>(samples - nb);
    Eigen::VectorXd scale(static_cast<Eigen::Index>(nb));
    for (std::size_t i = 0; i < nb; ++i) {
      const double v = std::abs(result.best[before[i]]);
      scale(static_cast<Eigen::Index>(i)) = v > 0.0 ? v : 1.0;
    }
    // In relative terms (d r / d ln p), so that parameters of very different sizes compare; the
    // normal matrix of the comparison points times (points / samples) is that of the samples.
    const Eigen::MatrixXd scaled = jacobian * scale.asDiagonal();
    const Eigen::MatrixXd normal =
        scaled.transpose() * scaled * (static_cast<double>(samples) / static_cast<double>(m));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(normal);
    const Eigen::VectorXd lambda = eig.eigenvalues();
    const double largest = lambda.cwiseAbs().maxCoeff();
    Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(nb));
    for (Eigen::Index k = 0; k < lambda.size(); ++k) {
      const Eigen::VectorXd v = eig.eigenvectors().col(k);
      if (largest > 0.0 && lambda(k) > 1e-10 * largest) {
        inverse += v * v.transpose() / lambda(k);
      } else {
        for (std::size_t i = 0; i < nb; ++i)
          if (std::abs(v(static_cast<Eigen::Index>(i))) > 0.1) undetermined[i] = true;
      }
    }
    covariance = s2 * scale.asDiagonal() * inverse * scale.asDiagonal();
  } else if (nb > 0) {
    result.warnings.push_back("the uncertainty could not be computed (a shifted parameter set did not simulate)");
  }
  // The full covariance over `fitted` (MOR included through the failure stress).
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  std::vector<Eigen::Index> slot(n, -1);
  for (std::size_t i = 0, b = 0; i < n; ++i)
    if (result.fitted[i] != Param::ModulusOfRupture) slot[i] = static_cast<Eigen::Index>(b++);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      if (slot[i] >= 0 && slot[j] >= 0) {
        full(ii, jj) = covariance(slot[i], slot[j]);
      } else if (slot[i] < 0 && slot[j] < 0) {  // MOR with itself
        full(ii, jj) = stress_gradient.dot(covariance * stress_gradient) +
                       at_best.failure_spread * at_best.failure_spread;
      } else {  // MOR with a parameter of the response before failure
        const Eigen::Index other = slot[i] >= 0 ? slot[i] : slot[j];
        full(ii, jj) = (covariance * stress_gradient)(other);
      }
    }
  for (std::size_t i = 0; i < n; ++i) {
    const Param q = result.fitted[i];
    const auto ii = static_cast<Eigen::Index>(i);
    const bool unknown = (slot[i] >= 0 && undetermined[static_cast<std::size_t>(slot[i])]) ||
                         (slot[i] < 0 && at_best.failure_stress < 0.0) || !jacobian_ok;
    result.standard_error[q] = unknown ? std::numeric_limits<double>::infinity() : std::sqrt(full(ii, ii));
    if (unknown && jacobian_ok)
      result.warnings.push_back(fmt::format(
          "{} is not determined by these curves (the misfit does not change with it)", param_info(q).name));
    for (std::size_t j = 0; j < n; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double d = std::sqrt(full(ii, ii) * full(jj, jj));
      result.correlation[i][j] = d > 0.0 ? full(ii, jj) / d : (i == j ? 1.0 : 0.0);
    }
  }

  const std::vector<double> u_best = encoding.encode(result.best);
  for (int i = 0; i < static_cast<int>(n); ++i) {
    const Param q = result.fitted[static_cast<std::size_t>(i)];
    const double u = u_best[static_cast<std::size_t>(i)];
    if (u > 1e-3 && u < 1.0 - 1e-3) continue;
    if (q == Param::ElasticLimit)
      result.warnings.push_back(fmt::format("elastic_limit / modulus_of_rupture is at a bound of its "
                                            "search range [{:.3g}, {:.3g}]",
                                            result.lower[q], result.upper[q]));
    else
      result.warnings.push_back(fmt::format("{} is at a bound of its search range [{:.4g}, {:.4g}] {}",
                                            param_info(q).name, result.lower[q], result.upper[q],
                                            param_info(q).unit));
  }
  for (std::string& w : literature_warnings(result.best)) result.warnings.push_back(std::move(w));
  result.evaluations = problem.evaluations();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace stemdem
