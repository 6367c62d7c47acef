#pragma once
// A laboratory test to calibrate on: an experiment file (TOML) describing the test and the CSV
// file of its measured curve, both read into SI units and checked value by value.
//
// Experiment file (docs/calibration.md has the full reference):
//   [experiment]  name, kind = "quasi_static" | "impact", weight, species, moisture_content, notes
//   [stem]        length, diameter | base_diameter + top_diameter, density
//   [setup]       span, support_radius, load_position;
//                 quasi-static: nose_radius, rate;
//                 impact: impactor_mass, impactor_shape = "cylinder" | "sphere", impactor_radius,
//                 impactor_length (cylinder), drop_height | impact_velocity
//   [data]        file (CSV, relative to the experiment file)
//
// CSV: a header of `name [unit]` cells (names in any case: `Force [kN]`; units as written),
// then one row of numbers per sample. Columns: `time`
// (s, ms, us), `displacement` (m, cm, mm, um), `force` (N, kN, MN). Quasi-static: displacement and
// force, time optional. Impact: time and force, displacement optional. Displacement is the
// loading point's (nose's, impactor's) travel into the stem, force the load it applies, both
// positive when pushing. Impact time counts from the first contact.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "core/names.hpp"

namespace stemdem {

enum class ExperimentKind { QuasiStatic, Impact };
enum class ImpactorShape { Cylinder, Sphere };

// Their names in experiment files (experiment.kind, setup.impactor_shape) and calibration.json.
inline constexpr std::array<NamedValue<ExperimentKind>, 2> kExperimentKindNames = {{
    {ExperimentKind::QuasiStatic, "quasi_static"},
    {ExperimentKind::Impact, "impact"},
}};
inline constexpr std::array<NamedValue<ImpactorShape>, 2> kImpactorShapeNames = {{
    {ImpactorShape::Cylinder, "cylinder"},
    {ImpactorShape::Sphere, "sphere"},
}};
std::string_view kind_name(ExperimentKind kind);

// The measured curve, in SI units. Columns that the CSV does not have are empty; the others
// all have the same number of samples (at least 2).
struct MeasuredCurve {
  std::string file;                   // the CSV file as opened (for messages and figures)
  std::vector<double> time;           // [s] strictly increasing
  std::vector<double> displacement;   // [m]
  std::vector<double> force;          // [N]
  std::size_t size() const { return force.size(); }
};

struct ExperimentSpec {
  std::string file;  // the experiment file as given
  // [experiment]
  std::string name;  // default: the file name without folder and extension
  ExperimentKind kind = ExperimentKind::QuasiStatic;
  double weight = 1.0;  // > 0: weight of this experiment in a joint calibration
  std::string species;  // metadata, optional
  std::optional<double> moisture_content;  // [-] water mass / dry mass (0.8 = 80 %), >= 0
  std::string notes;
  // [stem]
  double length = 0.0;                   // [m] > 0
  std::optional<double> diameter;        // [m] > 0; or a linear taper:
  std::optional<double> base_diameter;   // [m] > 0 at the stem's start
  std::optional<double> top_diameter;    // [m] > 0 at its end
  double density = 900.0;                // [kg/m^3] > 0, fresh wood
  // [setup]
  double span = 0.0;            // [m] between the support axes, centred on the stem; < length
  double support_radius = 0.0;  // [m] > 0, cylinder supports
  double load_position = 0.5;   // where the load is, as a fraction of the span from the first
                                // support, in (0, 1)
  // quasi-static
  double nose_radius = 0.0;     // [m] > 0, cylinder nose
  double rate = 0.0;            // [m/s] > 0, nose speed of the test
  // impact
  double impactor_mass = 0.0;   // [kg] > 0
  ImpactorShape impactor_shape = ImpactorShape::Cylinder;  // a cylinder across the stem or a sphere
  double impactor_radius = 0.0; // [m] > 0
  double impactor_length = 0.0; // [m] > 0, cylinder; default: 3 diameters of the stem
  std::optional<double> drop_height;      // [m] >= 0; or:
  std::optional<double> impact_velocity;  // [m/s] > 0 at first contact
  // [s] >= 0, impact: when the stem broke, counted from first contact (from a video, or the
  // force record); absent: it did not break. (Quasi-static failures are found in the curve.)
  std::optional<double> failure_time;
  // [data]
  MeasuredCurve curve;
  SourceLocation where;  // the experiment file

  double mean_diameter() const {
    return diameter ? *diameter : 0.5 * (base_diameter.value_or(0.0) + top_diameter.value_or(0.0));
  }
  // [m] the diameter at x [m] from the stem's start (linear taper, constant beyond its ends).
  double diameter_at(double x) const {
    if (diameter) return *diameter;
    const double s = std::clamp(x / length, 0.0, 1.0);
    return (1.0 - s) * base_diameter.value_or(0.0) + s * top_diameter.value_or(0.0);
  }
  // [m] from the stem's start: the first support (the supports are centred) and the load point.
  double first_support_x() const { return 0.5 * (length - span); }
  double load_x() const { return first_support_x() + load_position * span; }
};

// Section properties of a circle of diameter d [m]: second moment [m^4], section modulus [m^3].
inline double circle_second_moment(double d) { return std::numbers::pi * std::pow(d, 4) / 64.0; }
inline double circle_section_modulus(double d) { return std::numbers::pi * std::pow(d, 3) / 32.0; }

// Reads and checks an experiment file and its CSV (InputError naming the file, line and key, or
// for the CSV its line and column, and what was expected).
// parse_experiment: file_name is used in messages, stored in ExperimentSpec::file, gives the
// default name (its stem) and is where data.file is looked for: a relative data.file is relative
// to file_name's folder, so the CSV is read from disk here too. A CSV that cannot be read is an
// InputError at data.file ("key 'data.file': cannot read CSV file '<path tried>': <reason>");
// errors inside the CSV name the CSV file. For a sphere impactor impactor_length stays 0.
ExperimentSpec parse_experiment_file(const std::string& path);
ExperimentSpec parse_experiment(const std::string& toml_text, const std::string& file_name);

// Reads a measured curve: the CSV at `path` for an experiment of `kind` (the required columns
// depend on it). InputError naming the CSV file, line and column on any problem.
// The CSV: cells separated by commas, blanks (spaces, tabs) around cells ignored, lines that are
// blank or start with '#' skipped (but counted in line numbers), CRLF line ends and a UTF-8 byte
// order mark accepted. The first other line is the header, each cell `name [unit]`; every later
// line is one sample with one number per column (a leading '+' and exponents allowed; nan and
// inf rejected). Values are converted exactly: the decimal exponent is shifted in the text, so
// 12.5 [mm] gives the double nearest 0.0125 m. Messages read
//   file.csv:line:column: key '<header cell>': got <cell>, expected <what> [unit]
// (without column or key where the problem is a whole line or the file). parse_curve_csv:
// file_name is used in messages and stored in MeasuredCurve::file.
MeasuredCurve read_curve_csv(const std::string& path, ExperimentKind kind);
MeasuredCurve parse_curve_csv(const std::string& text, const std::string& file_name,
                              ExperimentKind kind);

// Factor from `unit` to SI for a CSV column (time: s, ms, us, µs; displacement: m, cm, mm, um,
// µm; force: N, kN, MN); nullopt for a unit not known for that column. Column names are not
// case-sensitive, units are (mN is not MN); micro may be written u, µ (U+00B5) or μ (U+03BC).
std::optional<double> si_factor(const std::string& column, const std::string& unit);

}  // namespace stemdem
