#pragma once
// The parameters a calibration fits: the stem material (MOE, elastic limit, MOR, alpha_NL,
// alpha_Unld), the bending damping ratio, the impactor-stem contact (linear stiffness,
// restitution) and a strain-rate factor on the strengths and stiffness of impact tests.
//
// Every parameter has a name (as in calibration.json and `--fix NAME=VALUE`), an SI unit, a
// display unit and the bounds of the search. Bounds are set around the beam-theory start
// (start_parameters) so that one search fits stems of any size.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/experiment.hpp"

namespace stemdem {

enum class Param : int {
  YoungsModulus,       // E, MOE [Pa]
  ElasticLimit,        // sigma_el [Pa], < MOR
  ModulusOfRupture,    // MOR [Pa]
  AlphaNl,             // k_NL / k_Elast [-]
  AlphaUnld,           // k_Unld / k_Elast [-]
  DampingRatio,        // bending damping, fraction of critical [-]
  ContactStiffness,    // impactor-stem linear contact stiffness [N/m]
  ContactRestitution,  // impactor-stem restitution [-]
  StrainRateFactor,    // multiplies E, sigma_el and MOR in impact experiments [-]
};
inline constexpr int kParamCount = 9;

struct ParamInfo {
  Param param;
  std::string_view name;          // "youngs_modulus"
  std::string_view symbol;        // "MOE"
  std::string_view unit;          // SI: "Pa"
  std::string_view display_unit;  // "GPa"
  double display_scale;           // SI value * display_scale = display value
  bool log_scale;                 // searched in log space (spans decades)
};
// The table of the parameters, {Param, name, ...} each, in Param order: parsing, printing and
// every loop over the parameters go through it.
const std::array<ParamInfo, kParamCount>& param_table();
const ParamInfo& param_info(Param p);
std::optional<Param> param_from_name(std::string_view name);
std::vector<std::string> param_names();
// "NAME=VALUE" (calibrate's --fix, the Python API's fix) -> the parameter and its value [SI].
// VALUE is a number in SI units or followed by a unit (blanks allowed between): stresses Pa,
// kPa, MPa, GPa (youngs_modulus=12GPa); the contact stiffness N/m, N/mm, kN/m, kN/mm, MN/m; the
// others are dimensionless. The value must be in the parameter's range: plausibility bounds
// for the dimensional ones (MOE 0.1-100 GPa, sigma_el and MOR 0.1-1000 MPa, contact stiffness
// 1e3-1e12 N/m: a value meant in GPa or MPa but written without its unit is refused), the
// scenario file's ranges for the others (alpha_NL in [0, 1), alpha_Unld > 0, damping ratio in
// [0, 1], restitution in (0, 1], strain-rate factor in (0, 10]). InputError at --fix quoting
// the item as given ("--fix youngs_modulus=12"), what was expected and how to write it.
std::pair<Param, double> parse_fixed_parameter(const std::string& item);

// A full parameter set, indexed by Param.
struct ParamValues {
  std::array<double, kParamCount> v{};
  double& operator[](Param p) { return v[static_cast<std::size_t>(p)]; }
  double operator[](Param p) const { return v[static_cast<std::size_t>(p)]; }
};

// Defaults of the parameters that are not fitted (and of alpha_NL, alpha_Unld starts).
ParamValues default_parameters();

// The starting point from beam theory on the experiments: MOE from the initial slope of the
// quasi-static force-displacement curves (E = F a^2 b^2 / (3 I L delta) for a load at a, b from
// the supports of span L), MOR from the peak force (sigma = M / W with M = F a b / L, W = pi d^3 /
// 32), the elastic limit from the end of the linear part. Impact-only calibrations take MOE
// from the literature mid-range (13 GPa) and MOR from the impact peak force. Writes the estimate
// and how it was found into `notes`.
ParamValues start_parameters(const std::vector<ExperimentSpec>& experiments,
                             std::vector<std::string>* notes = nullptr);

// Search bounds of p around the start (SI).
struct Bounds {
  double lower = 0.0, upper = 0.0;
};
Bounds search_bounds(Param p, const ParamValues& start);

}  // namespace stemdem
