// Tests of the calibration (calibration/calibrate.hpp, simulate.hpp, misfit.hpp, report.hpp,
// `stemdem calibrate`):
//   - the quasi-static loading path passes every measured displacement at its sample time, and
//     a failure is found where the force falls at non-decreasing displacement, not where an
//     unloading (of the trilinear law's shape, or of the model) takes it below half the peak;
//   - the misfit of exact expectations (a constant offset gives NRMSE = offset / peak);
//   - the round trip: a curve made by the model with known parameters, with a finer
//     discretisation (36 segments instead of the 30 the calibration uses), by explicit dynamics
//     at a slower loading (the calibration solves statically) and 2 % Gaussian noise, written as a CSV in mm and kN, is calibrated back by the command
//     line: MOE and MOR within 2 %, alpha_NL and alpha_Unld within 10 %, with the report,
//     the fit, the calibrated scenario (which runs) and the figure;
//   - an impact's own parameters (contact, damping) with the material held;
//   - command-line errors, and errors of the generated scenarios (a scenario rule broken by the
//     parameters, an unstable run) reported at the experiment file in its keys.
#include "calibration/calibrate.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "calibration/misfit.hpp"
#include "calibration/simulate.hpp"
#include "core/piecewise_linear.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

// A quasi-static experiment on a 1.2 m x 8 cm stem, span 1 m, whose nose goes through the
// displacements `knots` [m] (from 0), `per_leg` samples per leg; the forces are 0.
ExperimentSpec three_point_path(const std::vector<double>& knots, int per_leg) {
  ExperimentSpec e;
  e.file = "three_point.toml";
  e.name = "three_point";
  e.kind = ExperimentKind::QuasiStatic;
  e.length = 1.2;
  e.diameter = 0.08;
  e.span = 1.0;
  e.support_radius = 0.02;
  e.nose_radius = 0.02;
  e.rate = 0.001;
  for (std::size_t j = 0; j + 1 < knots.size(); ++j)
    for (int i = j == 0 ? 0 : 1; i <= per_leg; ++i)
      e.curve.displacement.push_back(knots[j] + (knots[j + 1] - knots[j]) * i / per_leg);
  e.curve.force.assign(e.curve.displacement.size(), 0.0);
  return e;
}

// The quasi-static experiment of the round trip: loaded to 15 mm, unloaded to 8 mm, reloaded to
// 45 mm (it breaks on the way).
ExperimentSpec three_point_experiment(int per_leg) {
  return three_point_path({0.0, 0.015, 0.008, 0.045}, per_leg);
}

ParamValues truth() {
  ParamValues p = default_parameters();
  p[Param::YoungsModulus] = 12e9;
  p[Param::ElasticLimit] = 30e6;
  p[Param::ModulusOfRupture] = 52e6;
  p[Param::AlphaNl] = 0.25;
  p[Param::AlphaUnld] = 1.3;
  return p;
}

TEST(LoadingPath, TheNosePassesEveryMeasuredDisplacementAtItsSampleTime) {
  const ExperimentSpec e = three_point_experiment(50);
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.turning_displacement, (std::vector<double>{0.0, 0.015, 0.008, 0.045}));
  const PiecewiseLinear velocity(prep.nose_velocity_z.times, prep.nose_velocity_z.values);
  ASSERT_EQ(prep.sample_time.size(), e.curve.size());
  for (std::size_t k = 0; k < e.curve.size(); ++k) {
    EXPECT_NEAR(-velocity.integral(prep.sample_time[k]), e.curve.displacement[k], 1e-9) << k;
    if (k > 0) {
      EXPECT_GT(prep.sample_time[k], prep.sample_time[k - 1]);
    }
  }
  EXPECT_GE(prep.nose_speed, e.rate);
  EXPECT_EQ(prep.measured_failure_time, -1.0) << "a zero force curve does not break";
}

TEST(LoadingPath, AFailureIsWhereTheForceFirstFallsBelowHalfThePeak) {
  ExperimentSpec e = three_point_experiment(10);
  for (std::size_t k = 0; k < e.curve.size(); ++k) e.curve.force[k] = k < 25 ? 1000.0 + static_cast<double>(k) : 10.0;
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, 0.5 * (prep.sample_time[24] + prep.sample_time[25]));
  EXPECT_EQ(prep.intact_until, prep.sample_time[24]);
}

// The force-displacement shape of the trilinear law (docs/model.md) of a mid-span load on the
// Euler-Bernoulli beam: stiffness K = 48 E I / L^3 up to the elastic-limit force
// F_el = 4 sigma_el W / L, then alpha_NL K; unloading and reloading on a line of alpha_Unld K
// from the largest displacement reached, the force never below 0 (the nose leaves the stem).
// A break at displacement `breaks_at` [m] (0: none) drops the force to 2 % of what it was.
std::vector<double> trilinear_forces(const ExperimentSpec& e, const ParamValues& p,
                                     double breaks_at = 0.0) {
  const double d = *e.diameter, L = e.span;
  const double K = 48.0 * p[Param::YoungsModulus] * circle_second_moment(d) / (L * L * L);
  const double f_el = 4.0 * p[Param::ElasticLimit] * circle_section_modulus(d) / L;
  auto envelope = [&](double x) {
    return x <= f_el / K ? K * x : f_el + p[Param::AlphaNl] * K * (x - f_el / K);
  };
  std::vector<double> force;
  double reached = 0.0;
  bool broken = false;
  for (const double x : e.curve.displacement) {
    reached = std::max(reached, x);
    broken = broken || (breaks_at > 0.0 && x >= breaks_at);
    const double f = std::max(0.0, envelope(reached) - p[Param::AlphaUnld] * K * (reached - x));
    force.push_back(broken ? 0.02 * f : f);
  }
  return force;
}

// Issue 16: a load-unload test that does not break was taken as breaking where the unloading
// took the force below half the peak (and MOR came from there, 23 % low).
TEST(LoadingPath, ALoadUnloadCurveOfTheTrilinearLawThatDoesNotBreakHasNoFailure) {
  ExperimentSpec e = three_point_path({0.0, 0.015, 0.003}, 40);
  e.curve.force = trilinear_forces(e, truth());
  const auto peak = std::max_element(e.curve.force.begin(), e.curve.force.end());
  ASSERT_EQ(peak - e.curve.force.begin(), 40) << "the peak at the turning point";
  ASSERT_LT(e.curve.force.back(), 0.5 * *peak) << "the unloading goes below half the peak";
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, -1.0);
  EXPECT_EQ(prep.intact_until, prep.sample_time.back());
}

// The same with a reload that stays below the first peak: its start, below half the peak at
// increasing displacement, is not a fall either.
TEST(LoadingPath, AReloadFromBelowHalfThePeakIsNotAFailure) {
  ExperimentSpec e = three_point_path({0.0, 0.015, 0.003, 0.012}, 40);
  e.curve.force = trilinear_forces(e, truth());
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, -1.0);
}

// The model's own load-unload curve (no failure, MOR not reached): no failure either.
TEST(LoadingPath, AModelMadeLoadUnloadCurveThatDoesNotBreakHasNoFailure) {
  ExperimentSpec e = three_point_path({0.0, 0.015, 0.003}, 20);
  const SimulatedCurve made = simulate(prepare_experiment(e, truth()), truth());
  ASSERT_FALSE(made.broke);
  e.curve.force = made.sample_force;
  ASSERT_LT(e.curve.force.back(), 0.25 * made.peak_force);
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, -1.0);
  EXPECT_EQ(prep.intact_until, prep.sample_time.back());
}

// A break on the reload after an unloading below half the peak is still found, at the drop:
// loading to 15 mm, unloading to 3 mm, reloading past the first peak to 30 mm, breaking at 25 mm.
TEST(LoadingPath, ABreakOnTheReloadAfterAnUnloadingBelowHalfThePeakIsFound) {
  ExperimentSpec e = three_point_path({0.0, 0.015, 0.003, 0.030}, 60);
  e.curve.force = trilinear_forces(e, truth(), 0.025);
  // Reload samples 121..180 go from 3 mm to 30 mm in steps of 0.45 mm: 25 mm is sample
  // 121 + (25 - 3.45) / 0.45 = 168.9 -> the first broken sample is 169.
  ASSERT_LT(e.curve.displacement[168], 0.025);
  ASSERT_GE(e.curve.displacement[169], 0.025);
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, 0.5 * (prep.sample_time[168] + prep.sample_time[169]));
  EXPECT_EQ(prep.intact_until, prep.sample_time[168]);
}

// A drop recorded at a held displacement (the nose does not move back) is a break.
TEST(LoadingPath, AFallAtAHeldDisplacementIsAFailure) {
  ExperimentSpec e = three_point_path({0.0, 0.015}, 30);
  e.curve.force = trilinear_forces(e, truth());
  e.curve.displacement.push_back(e.curve.displacement.back());
  e.curve.force.push_back(0.01 * e.curve.force.back());
  const PreparedExperiment prep = prepare_experiment(e, truth());
  EXPECT_EQ(prep.measured_failure_time, 0.5 * (prep.sample_time[30] + prep.sample_time[31]));
}

// Issue 16 §4: the simulations of a calibration run generated scenarios; their errors name the
// experiment file and its keys, not the scenario's (materials[0], simulation.time_step).
TEST(SimulateErrors, AScenarioRuleBrokenByTheParametersIsReportedAtTheExperimentFile) {
  ExperimentSpec e = three_point_experiment(10);
  e.where = SourceLocation{"stem.toml", 0, 0};
  ParamValues p = truth();
  p[Param::AlphaUnld] = 0.1;  // below alpha_nl = 0.25: the trilinear law has no such unloading
  const PreparedExperiment prep = prepare_experiment(e, truth());
  try {
    simulate(prep, p);
    FAIL() << "simulated";
  } catch (const InputError& err) {
    const std::string what = err.what();
    EXPECT_THAT(what, ::testing::StartsWith("stem.toml: experiment 'three_point' cannot be simulated (MOE 12 GPa, "
                                            "sigma_el 30 MPa, MOR 52 MPa): "));
    EXPECT_THAT(what, HasSubstr("alpha_unld (0.1) must be greater than alpha_nl (0.25)"));
    EXPECT_THAT(what, HasSubstr("check stem.density and the parameters (youngs_modulus"));
    EXPECT_THAT(what, ::testing::Not(HasSubstr("materials[")));
    EXPECT_EQ(err.key(), "");
  }
}

TEST(SimulateErrors, AnUnstableRunNamesTheExperimentNotTheScenarioTimeStep) {
  ExperimentSpec e = three_point_experiment(10);
  e.file = "stem.toml";
  SimulationSettings unstable;
  unstable.time_step_safety = 3.0;  // three times the stability limit
  unstable.quasi_static_solver = SolverKind::Dynamic;  // the static solver has no time step
  const PreparedExperiment prep = prepare_experiment(e, truth(), unstable);
  try {
    simulate(prep, truth());
    FAIL() << "simulated";
  } catch (const SimulationError& err) {
    const std::string what = err.what();
    EXPECT_THAT(what, ::testing::StartsWith("stem.toml: experiment 'three_point' (MOE 12 GPa, sigma_el 30 MPa, "
                                            "MOR 52 MPa): the run became unstable at t = "));
    EXPECT_THAT(what, HasSubstr("The calibration chooses the time step (3 of the stability limit): check "
                                "stem.length, stem.diameter, stem.density, setup.span, setup.nose_radius, "
                                "setup.rate and the parameters"));
    EXPECT_THAT(what, ::testing::Not(HasSubstr("simulation.time_step")));
  } catch (const InputError& err) {
    FAIL() << err.what();
  }
}

TEST(Misfit, AConstantOffsetGivesItsRatioToThePeakAndTheMeasuredCurveZero) {
  ExperimentSpec e = three_point_experiment(20);
  for (std::size_t k = 0; k < e.curve.size(); ++k) e.curve.force[k] = 4000.0 * e.curve.displacement[k] / 0.045;
  PreparedExperiment prep = prepare_experiment(e, truth());
  SimulatedCurve s;  // the measured curve itself, densely, plus 50 N
  for (std::size_t k = 0; k < e.curve.size(); ++k) {
    s.time.push_back(prep.sample_time[k]);
    s.force.push_back(e.curve.force[k] + 50.0);
    s.displacement.push_back(e.curve.displacement[k]);
  }
  const Misfit m = misfit(prep, s);
  EXPECT_NEAR(m.force_nrmse, 50.0 / 4000.0, 1e-12);
  EXPECT_EQ(m.displacement_nrmse, -1.0);
  for (double& f : s.force) f -= 50.0;
  EXPECT_NEAR(misfit(prep, s).force_nrmse, 0.0, 1e-12);
  std::vector<double> r;
  append_residuals(prep, s, 2.0 * e.weight, r);  // half the weight
  EXPECT_EQ(static_cast<int>(r.size()), comparison_points(prep));
}

TEST(Literature, WarnsOutsideTheRangeOfFreshConifers) {
  ParamValues p = truth();
  EXPECT_TRUE(literature_warnings(p).empty());
  p[Param::YoungsModulus] = 9e9;
  p[Param::ModulusOfRupture] = 70e6;
  const auto w = literature_warnings(p);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_THAT(w[0], HasSubstr("MOE = 9 GPa is outside the range of fresh conifer stems, 10.6-15.6 GPa"));
  EXPECT_THAT(w[1], HasSubstr("MOR = 70 MPa is outside"));
}

TEST(CalibrationRoundTrip, AQuasiStaticCurveWithNoiseGivesItsParametersBack) {
  const test::TempDir dir;
  // The "measurement": finer stem, ten times slower loading, smaller time step.
  ExperimentSpec e = three_point_experiment(666);
  SimulationSettings lab;
  lab.segments = 36;
  lab.quasi_static_periods = 40;
  lab.time_step_safety = 0.5;
  lab.quasi_static_solver = SolverKind::Dynamic;  // the calibration's default is static
  const SimulatedCurve measured = simulate(prepare_experiment(e, truth(), lab), truth());
  ASSERT_TRUE(measured.broke);
  double peak = 0.0;
  for (const double f : measured.sample_force) peak = std::max(peak, f);
  std::mt19937_64 rng(test::test_seed(20161));
  std::normal_distribution<double> noise(0.0, 0.02 * peak);
  {
    std::ofstream csv(dir.path() / "curve.csv");
    csv << "# synthetic, 2 % noise\ndisplacement [mm], force [kN]\n";
    for (std::size_t k = 0; k < e.curve.size(); ++k)
      csv << fmt::format("{:.5f},{:.5f}\n", 1e3 * e.curve.displacement[k],
                         1e-3 * (measured.sample_force[k] + noise(rng)));
    std::ofstream toml(dir.path() / "stem.toml");
    toml << "[experiment]\nkind = \"quasi_static\"\nname = \"stem A\"\n"
            "[stem]\nlength = 1.2\ndiameter = 0.08\n"
            "[setup]\nspan = 1.0\nsupport_radius = 0.02\nnose_radius = 0.02\nrate = 0.001\n"
            "[data]\nfile = \"curve.csv\"\n";
  }
  const test::Outcome o = test::run_stemdem(dir.path(), {"calibrate", "stem.toml", "--out", "calib"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("wrote in calib/: fit_stem_A.csv, calibrated_stem_A.toml, calibration.json"));
  // Issue 16 §4: the results, then what was written (the figure's line included).
  const std::size_t results = o.out.find("stem A: force NRMSE");
  ASSERT_NE(results, std::string::npos) << o.out;
  EXPECT_LT(results, o.out.find("  wrote ")) << o.out;
  EXPECT_LT(o.out.find("youngs_modulus"), results) << o.out;
  const nlohmann::json j = nlohmann::json::parse(test::read_text(dir.path() / "calib" / "calibration.json"));
  const ParamValues t = truth();
  auto relative_error = [&](Param q) {
    const double v = j["parameters"][std::string(param_info(q).name)]["value"].get<double>();
    return std::abs(v / t[q] - 1.0);
  };
  EXPECT_LT(relative_error(Param::YoungsModulus), 0.02);
  EXPECT_LT(relative_error(Param::ModulusOfRupture), 0.02);
  EXPECT_LT(relative_error(Param::AlphaNl), 0.10);
  EXPECT_LT(relative_error(Param::AlphaUnld), 0.10);
  EXPECT_LT(relative_error(Param::ElasticLimit), 0.10);
  for (const char* name : {"youngs_modulus", "elastic_limit", "modulus_of_rupture", "alpha_nl", "alpha_unld"}) {
    const auto& p = j["parameters"][name];
    EXPECT_TRUE(p["fitted"].get<bool>()) << name;
    ASSERT_TRUE(p["standard_error"].is_number()) << name;
    EXPECT_GT(p["standard_error"].get<double>(), 0.0) << name;
  }
  EXPECT_EQ(j["parameters"]["youngs_modulus"]["display_unit"], "GPa");
  EXPECT_TRUE(j["literature"]["moe_gpa"]["inside"].get<bool>());
  const auto& fit = j["experiments"][0];
  EXPECT_EQ(fit["name"], "stem A");
  // Before the failure the fit is at the noise (2 % of the peak); the failure itself within 2 %
  // of the measured displacement (a break one sample off counts that sample fully in the NRMSE
  // of the whole curve, issue 16 §3).
  EXPECT_LT(fit["force_nrmse_before_failure"].get<double>(), 0.025) << "about the noise";
  ASSERT_TRUE(fit["failure_displacement_error"].is_number());
  EXPECT_LT(std::abs(fit["failure_displacement_error"].get<double>()), 0.02);
  EXPECT_LT(fit["force_nrmse"].get<double>(), 0.05);
  EXPECT_LT(std::abs(fit["peak_force_error"].get<double>()), 0.05);
  EXPECT_TRUE(fit["measured_failure"].get<bool>());
  // The calibrated scenario runs and breaks the stem as the measurement did.
  const test::Outcome run = test::run_stemdem(dir.path(), {"run", "calib/calibrated_stem_A.toml", "--quiet", "--out", "rerun"});
  ASSERT_EQ(run.exit_code(), 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(test::read_text(dir.path() / "rerun" / "summary.json"));
  EXPECT_FALSE(summary["failures"].empty());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "calib" / "calibration.png"));
  const std::vector<std::string> lines = test::lines_of(test::read_text(dir.path() / "calib" / "fit_stem_A.csv"));
  EXPECT_EQ(lines.size(), e.curve.size() + 1);
}

// A stop request: before the first simulation, and after some (as Ctrl-C in the Python API,
// set from the progress callback): calibrate() throws CalibrationInterrupted, promptly.
TEST(Calibrate, AStopRequestEndsTheSearchWithCalibrationInterrupted) {
  ExperimentSpec e = three_point_experiment(20);
  const SimulatedCurve measured = simulate(prepare_experiment(e, truth(), {}), truth());
  e.curve.force = measured.sample_force;
  volatile std::sig_atomic_t stop = 1;
  CalibrationOptions options;
  options.threads = 1;
  options.stop_requested = &stop;
  int simulations = 0;
  options.on_progress = [&](int evaluations, double) { simulations = evaluations; };
  EXPECT_THROW(calibrate({e}, options), CalibrationInterrupted);
  EXPECT_EQ(simulations, 0);
  stop = 0;
  options.on_progress = [&](int evaluations, double) {
    simulations = evaluations;
    if (evaluations == 5) stop = 1;
  };
  EXPECT_THROW(calibrate({e}, options), CalibrationInterrupted);
  EXPECT_EQ(simulations, 5);  // one thread: no simulation after the request
}

// The impact's own parameters with the material held (a single impact does not determine the
// trilinear parameters: docs/calibration.md): the example's synthetic curve (36 segments,
// contact 3e7 N/m, restitution 0.4, damping 0.04, 2 % noise), calibrated with 30 segments. The
// contact stiffness comes back within 5 %; restitution and damping, which the curve determines
// less, within three of their reported standard errors.
TEST(CalibrationRoundTrip, AnImpactGivesItsContactStiffnessBackWithTheMaterialHeld) {
  const test::TempDir dir;
  const test::Outcome o = test::run_stemdem(
      dir.path(), {"calibrate", test::example_path("calibration/spruce_drop_weight.toml").string(),
                   "--out", "calib", "--quiet", "--fix", "youngs_modulus=12e9", "--fix",
                   "elastic_limit=30e6", "--fix", "modulus_of_rupture=52e6", "--fix",
                   "alpha_nl=0.25", "--fix", "alpha_unld=1.3"});
  ASSERT_EQ(o.exit_code(), 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(test::read_text(dir.path() / "calib" / "calibration.json"));
  EXPECT_EQ(j["fitted"], (nlohmann::json{"damping_ratio", "contact_stiffness", "contact_restitution"}));
  const auto& p = j["parameters"];
  EXPECT_EQ(p["youngs_modulus"]["value"].get<double>(), 12e9) << "held";
  EXPECT_FALSE(p["youngs_modulus"]["fitted"].get<bool>());
  EXPECT_LT(std::abs(p["contact_stiffness"]["value"].get<double>() / 3e7 - 1.0), 0.05);
  for (const auto& [name, value] : {std::pair{"contact_restitution", 0.4}, std::pair{"damping_ratio", 0.04}}) {
    ASSERT_TRUE(p[name]["standard_error"].is_number()) << name;
    EXPECT_LE(std::abs(p[name]["value"].get<double>() - value), 3.0 * p[name]["standard_error"].get<double>()) << name;
  }
  const auto& fit = j["experiments"][0];
  EXPECT_EQ(fit["kind"], "impact");
  EXPECT_LT(fit["force_nrmse"].get<double>(), 0.04);
  EXPECT_TRUE(fit["displacement_nrmse"].is_number());
}

TEST(CalibrateCommand, BadOptionsAndFilesExitWith2NamingTheProblem) {
  const test::TempDir dir;
  test::write_text(dir.path() / "bad.toml", "[experiment]\nkind = \"quasi_static\"\n");
  const test::Outcome missing = test::run_stemdem(dir.path(), {"calibrate", "bad.toml"});
  EXPECT_EQ(missing.exit_code(), 2);
  EXPECT_THAT(missing.err, HasSubstr("bad.toml"));
  const test::Outcome fix = test::run_stemdem(
      dir.path(), {"calibrate", test::example_path("calibration/spruce_three_point.toml").string(), "--fix", "youngs_modulos=1.2e10"});
  EXPECT_EQ(fix.exit_code(), 2);
  EXPECT_THAT(fix.err, HasSubstr("did you mean 'youngs_modulus'?"));
  const test::Outcome value = test::run_stemdem(
      dir.path(), {"calibrate", test::example_path("calibration/spruce_three_point.toml").string(), "--fix", "alpha_unld=abc"});
  EXPECT_EQ(value.exit_code(), 2);
  EXPECT_THAT(value.err, HasSubstr("expected NAME=VALUE with VALUE a number"));
  // Issue 16 §4: a value meant in GPa, refused before the search.
  const test::Outcome pascals = test::run_stemdem(
      dir.path(), {"calibrate", test::example_path("calibration/spruce_three_point.toml").string(), "--fix", "youngs_modulus=12"});
  EXPECT_EQ(pascals.exit_code(), 2);
  EXPECT_THAT(pascals.err, HasSubstr("got '--fix youngs_modulus=12', that is 12 Pa, expected youngs_modulus (MOE) in "
                                     "[0.1, 100] GPa; a value without a unit is in Pa: for 12 GPa write "
                                     "--fix youngs_modulus=12GPa"));
  EXPECT_EQ(pascals.out, "") << "nothing run";
  const test::Outcome rate = test::run_stemdem(
      dir.path(), {"calibrate", test::example_path("calibration/spruce_three_point.toml").string(), "--strain-rate-factor"});
  EXPECT_EQ(rate.exit_code(), 2);
  EXPECT_THAT(rate.err, HasSubstr("quasi-static and impact experiments together"));
  const test::Outcome none = test::run_stemdem(dir.path(), {"calibrate", "nothing.toml"});
  EXPECT_EQ(none.exit_code(), 2);
}

}  // namespace
}  // namespace stemdem
