#include "calibration/report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "core/format.hpp"
#include "core/version.hpp"
#include "io/csv.hpp"
#include "scenario/write.hpp"

namespace stemdem {

namespace {

// JSON has no infinity: a parameter the curves do not determine gets null.
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// The files of one experiment in the output folder.
std::string fit_file(const ExperimentSpec& e) { return "fit_" + file_stem(e.name) + ".csv"; }
std::string scenario_file(const ExperimentSpec& e) { return "calibrated_" + file_stem(e.name) + ".toml"; }

bool is_fitted(const CalibrationResult& r, Param q) {
  for (const Param f : r.fitted)
    if (f == q) return true;
  return false;
}

}  // namespace

std::string file_stem(const std::string& name) {
  std::string out;
  for (const char c : name)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "experiment" : out;
}

nlohmann::json calibration_json(const CalibrationResult& r) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const ParamInfo& info : param_table()) {
    const Param q = info.param;
    const bool fitted = is_fitted(r, q);
    nlohmann::json p = {
        {"symbol", info.symbol},
        {"value", r.best[q]},
        {"unit", info.unit},
        {"display_value", r.best[q] * info.display_scale},
        {"display_unit", info.display_unit},
        {"fitted", fitted},
    };
    if (fitted) {
      p["standard_error"] = number_or_null(r.standard_error[q]);
      p["relative_error"] = number_or_null(r.best[q] != 0.0 ? r.standard_error[q] / std::abs(r.best[q])
                                                            : r.standard_error[q]);
      p["start"] = r.start[q];
      if (q == Param::ElasticLimit)
        p["search_range_ratio_to_mor"] = {r.lower[q], r.upper[q]};
      else
        p["search_range"] = {r.lower[q], r.upper[q]};
    }
    parameters[std::string(info.name)] = p;
  }
  nlohmann::json experiments = nlohmann::json::array();
  for (const ExperimentFit& f : r.fits) {
    const ExperimentSpec& e = f.prepared.experiment;
    nlohmann::json x = {
        {"name", e.name},
        {"file", e.file},
        {"data_file", e.curve.file},
        {"fit_file", fit_file(e)},
        {"scenario_file", scenario_file(e)},
        {"kind", kind_name(e.kind)},
        {"weight", e.weight},
        {"samples", e.curve.size()},
        {"force_nrmse", f.misfit.force_nrmse},
        {"displacement_nrmse", f.misfit.displacement_nrmse >= 0.0 ? nlohmann::json(f.misfit.displacement_nrmse)
                                                                  : nlohmann::json()},
        {"misfit", f.misfit.value},
        {"peak_force_measured", f.misfit.peak_force_measured},
        {"peak_force_calibrated", f.misfit.peak_force_simulated},
        {"peak_force_error", f.misfit.peak_force_error},
        {"force_nrmse_before_failure", f.misfit.force_nrmse_before_failure},
        {std::string(e.kind == ExperimentKind::Impact ? "failure_time_error" : "failure_displacement_error"),
         std::isfinite(f.misfit.failure_error) ? nlohmann::json(f.misfit.failure_error) : nlohmann::json()},
        {"measured_failure", f.prepared.measured_failure_time >= 0.0},
        {"calibrated_stem_breaks", f.curve.broke},
        {"segments", f.prepared.segments},
        {"time_step_safety", f.prepared.time_step_safety},
        {"simulated_duration", f.prepared.duration},
    };
    if (e.kind == ExperimentKind::QuasiStatic) {
      x["lab_rate"] = e.rate;
      x["simulated_nose_speed"] = f.prepared.nose_speed;
    } else {
      x["impact_velocity"] = f.prepared.impact_velocity;
    }
    if (!e.species.empty()) x["species"] = e.species;
    if (e.moisture_content) x["moisture_content"] = *e.moisture_content;
    experiments.push_back(x);
  }
  nlohmann::json fitted_names = nlohmann::json::array();
  for (const Param q : r.fitted) fitted_names.push_back(param_info(q).name);
  const double moe = r.best[Param::YoungsModulus], mor = r.best[Param::ModulusOfRupture];
  nlohmann::json out = {
      {"stemdem_version", kVersion},
      {"git_revision", kGitRevision},
      {"parameters", parameters},
      {"fitted", fitted_names},
      {"correlation", r.correlation},
      {"objective", r.objective},
      {"metric",
       "J = sum_e w_e m_e^2 / sum_e w_e; m_e = force NRMSE along the measured path (quasi-static), "
       "sqrt((force NRMSE^2 + displacement NRMSE^2)/2) against time through a 0.5 ms moving "
       "average (impact); NRMSE = RMS difference / largest measured value (docs/calibration.md)"},
      {"experiments", experiments},
      {"literature",
       {{"source", "Lundstrom et al. 2008, fresh silver fir and Norway spruce stems"},
        {"moe_gpa", {{"value", 1e-9 * moe}, {"range", {1e-9 * kLiteratureMoeLow, 1e-9 * kLiteratureMoeHigh}},
                     {"inside", moe >= kLiteratureMoeLow && moe <= kLiteratureMoeHigh}}},
        {"mor_mpa", {{"value", 1e-6 * mor}, {"range", {1e-6 * kLiteratureMorLow, 1e-6 * kLiteratureMorHigh}},
                     {"inside", mor >= kLiteratureMorLow && mor <= kLiteratureMorHigh}}}}},
      {"warnings", r.warnings},
      {"notes", r.notes},
      {"simulations", r.evaluations},
      {"threads", r.threads},
      {"wall_time", r.wall_seconds},
  };
  return out;
}

std::string fit_csv(const ExperimentFit& fit) {
  const ExperimentSpec& e = fit.prepared.experiment;
  const MeasuredCurve& c = e.curve;
  std::string out =
      "time [s],measured_displacement [m],measured_force [N],calibrated_displacement [m],"
      "calibrated_force [N]\n";
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double t = c.time.empty() ? fit.prepared.sample_time[k] : c.time[k];
    const double d = c.displacement.empty() ? NAN : c.displacement[k];
    out += fmt::format("{},{},{},{},{}\n", format_number(t), std::isnan(d) ? "" : format_number(d),
                       format_number(c.force[k]), format_number(fit.curve.sample_displacement[k]),
                       format_number(fit.curve.sample_force[k]));
  }
  return out;
}

std::vector<std::string> write_calibration_outputs(const std::string& dir,
                                                   const CalibrationResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output folder '{}': {}", dir, ec.message()));
  const std::filesystem::path base(dir);
  std::vector<std::string> written;
  auto write = [&](const std::string& name, const std::string& text) {
    write_file_atomically((base / name).string(), text);
    written.push_back(name);
  };
  for (const ExperimentFit& f : r.fits) {
    const ExperimentSpec& e = f.prepared.experiment;
    write(fit_file(e), fit_csv(f));
    ScenarioSpec spec = experiment_scenario(f.prepared, r.best);
    spec.output.vtk_interval = spec.simulation.duration / 100.0;
    const std::string header = fmt::format(
        "The {} test of {} with the calibrated parameters (stemdem {} calibrate).\n"
        "The stem material [materials.wood] is the calibrated one: copy it into other scenarios.\n"
        "Run it with: stemdem run {} --out DIR",
        e.kind == ExperimentKind::Impact ? "drop-weight impact" : "quasi-static three-point bending",
        e.file, kVersion, scenario_file(e));
    write(scenario_file(e), scenario_to_toml(spec, header));
  }
  write("calibration.json", calibration_json(r).dump(2) + "\n");
  return written;
}

}  // namespace stemdem
