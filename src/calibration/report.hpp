#pragma once
// What a calibration leaves in its output folder DIR (docs/calibration.md):
//   calibration.json            the parameters with units, uncertainties, bounds and starts; the
//                               fit of every experiment; literature check; warnings; settings
//   fit_<experiment>.csv        measured and calibrated curves at the measured samples
//   calibrated_<experiment>.toml  the scenario of the experiment with the calibrated material,
//                               ready for `stemdem run`
//   calibration.png             the figure (drawn by scripts/plot_calibration.py; not here)
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibrate.hpp"

namespace stemdem {

nlohmann::json calibration_json(const CalibrationResult& result);

// The CSV of one experiment's fit: time [s], displacement [m] and force [N] measured, and the
// calibrated displacement [m] and force [N], one row per measured sample.
std::string fit_csv(const ExperimentFit& fit);

// File-name-safe form of an experiment name (letters, digits, '-', '_'; others become '_').
std::string file_stem(const std::string& name);

// Writes calibration.json, fit_*.csv and calibrated_*.toml into dir (created if needed),
// atomically; returns the file names written.
std::vector<std::string> write_calibration_outputs(const std::string& dir,
                                                   const CalibrationResult& result);

}  // namespace stemdem
