#include "calibration/parameters.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/error.hpp"
#include "core/names.hpp"

namespace stemdem {

namespace {

constexpr std::array<ParamInfo, kParamCount> kInfo = {{
    {Param::YoungsModulus, "youngs_modulus", "MOE", "Pa", "GPa", 1e-9, true},
    {Param::ElasticLimit, "elastic_limit", "sigma_el", "Pa", "MPa", 1e-6, true},
    {Param::ModulusOfRupture, "modulus_of_rupture", "MOR", "Pa", "MPa", 1e-6, true},
    {Param::AlphaNl, "alpha_nl", "alpha_NL", "-", "-", 1.0, false},
    {Param::AlphaUnld, "alpha_unld", "alpha_Unld", "-", "-", 1.0, false},
    {Param::DampingRatio, "damping_ratio", "zeta", "-", "-", 1.0, false},
    {Param::ContactStiffness, "contact_stiffness", "k_contact", "N/m", "MN/m", 1e-6, true},
    {Param::ContactRestitution, "contact_restitution", "e_contact", "-", "-", 1.0, false},
    {Param::StrainRateFactor, "strain_rate_factor", "f_rate", "-", "-", 1.0, false},
}};
// ParamValues is indexed by Param: the table is in that order.
constexpr bool in_param_order() {
  for (std::size_t k = 0; k < kInfo.size(); ++k)
    if (static_cast<std::size_t>(kInfo[k].param) != k) return false;
  return true;
}
static_assert(in_param_order(), "kInfo must list the parameters in the order of enum Param");

struct CurveFeatures {
  double peak_force = 0.0;           // [N]
  std::size_t peak_index = 0;
  double initial_slope = 0.0;        // [N/m] quasi-static only, 0 if not found
  double end_of_linear_force = 0.0;  // [N] where the curve leaves the initial slope by 5 %
};

// Initial slope: least squares through the origin-free line of the first loading between 10 %
// and 40 % of the peak force; end of the linear part: the first point past 40 % of the peak
// where the force falls 5 % below that line.
CurveFeatures features(const MeasuredCurve& c, bool with_displacement) {
  CurveFeatures f;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.force[k] > f.peak_force) {
      f.peak_force = c.force[k];
      f.peak_index = k;
    }
  if (!with_displacement || c.displacement.empty() || f.peak_force <= 0.0) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 0; k <= f.peak_index; ++k) {
    const double F = c.force[k];
    if (F < 0.1 * f.peak_force) continue;
    if (F > 0.4 * f.peak_force) break;
    const double x = c.displacement[k];
    sx += x;
    sy += F;
    sxx += x * x;
    sxy += x * F;
    ++n;
  }
  const double det = n * sxx - sx * sx;
  if (n < 3 || !(det > 0.0)) return f;
  f.initial_slope = (n * sxy - sx * sy) / det;
  const double intercept = (sy - f.initial_slope * sx) / n;
  f.end_of_linear_force = f.peak_force;
  for (std::size_t k = 0; k <= f.peak_index; ++k) {
    const double line = intercept + f.initial_slope * c.displacement[k];
    if (c.force[k] > 0.4 * f.peak_force && c.force[k] < 0.95 * line) {
      f.end_of_linear_force = c.force[k];
      break;
    }
  }
  return f;
}

}  // namespace

const std::array<ParamInfo, kParamCount>& param_table() { return kInfo; }

const ParamInfo& param_info(Param p) { return kInfo[static_cast<std::size_t>(p)]; }

std::optional<Param> param_from_name(std::string_view name) {
  for (const ParamInfo& info : kInfo)
    if (info.name == name) return info.param;
  return std::nullopt;
}

std::vector<std::string> param_names() {
  std::vector<std::string> out;
  for (const ParamInfo& i : kInfo) out.emplace_back(i.name);
  return out;
}

ParamValues default_parameters() {
  ParamValues p;
  p[Param::YoungsModulus] = 13e9;       // mid-range of fresh conifers (Lundstrom et al. 2008)
  p[Param::ModulusOfRupture] = 51e6;    // idem
  p[Param::ElasticLimit] = 0.6 * 51e6;
  p[Param::AlphaNl] = 0.2;
  p[Param::AlphaUnld] = 1.0;
  p[Param::DampingRatio] = 0.05;
  p[Param::ContactStiffness] = 5e7;     // steel impactor on fresh wood
  p[Param::ContactRestitution] = 0.5;
  p[Param::StrainRateFactor] = 1.0;
  return p;
}

ParamValues start_parameters(const std::vector<ExperimentSpec>& experiments,
                             std::vector<std::string>* notes) {
  ParamValues p = default_parameters();
  auto note = [&](std::string text) {
    if (notes) notes->push_back(std::move(text));
  };
  // Averages over the experiments that give each estimate (several stems of one material).
  double moe_sum = 0.0, mor_sum = 0.0, ratio_sum = 0.0;
  int moe_n = 0, mor_n = 0, ratio_n = 0;
  for (const ExperimentSpec& e : experiments) {
    const bool qs = e.kind == ExperimentKind::QuasiStatic;
    const CurveFeatures f = features(e.curve, qs);
    const double d = e.diameter_at(e.load_x());
    const double a = e.load_position * e.span, b = e.span - a;
    if (qs && f.initial_slope > 0.0) {
      const double E = f.initial_slope * a * a * b * b / (3.0 * circle_second_moment(d) * e.span);
      moe_sum += E;
      ++moe_n;
      note(fmt::format("{}: initial slope {:.4g} N/mm -> MOE {:.4g} GPa", e.name,
                       1e-3 * f.initial_slope, 1e-9 * E));
    }
    if (f.peak_force > 0.0 && qs) {
      const double mor = f.peak_force * a * b / e.span / circle_section_modulus(d);
      mor_sum += mor;
      ++mor_n;
      note(fmt::format("{}: peak force {:.4g} kN -> MOR {:.4g} MPa", e.name, 1e-3 * f.peak_force,
                       1e-6 * mor));
      if (qs && f.end_of_linear_force > 0.0) {
        ratio_sum += f.end_of_linear_force / f.peak_force;
        ++ratio_n;
      }
    }
  }
  if (moe_n > 0) p[Param::YoungsModulus] = moe_sum / moe_n;
  else note("no quasi-static initial slope: MOE starts at 13 GPa (literature mid-range)");
  if (mor_n > 0) p[Param::ModulusOfRupture] = mor_sum / mor_n;
  else note("no quasi-static peak force: MOR starts at 51 MPa (literature mid-range; impact peaks "
            "carry inertia)");
  const double ratio = ratio_n > 0 ? std::clamp(ratio_sum / ratio_n, 0.3, 0.9) : 0.6;
  p[Param::ElasticLimit] = ratio * p[Param::ModulusOfRupture];
  return p;
}

Bounds search_bounds(Param p, const ParamValues& start) {
  const double s = start[p];
  switch (p) {
    case Param::YoungsModulus:
      return {s / 3.0, s * 3.0};
    case Param::ModulusOfRupture:
      return {s / 2.0, s * 2.0};
    case Param::ElasticLimit:  // searched as sigma_el / MOR (calibrate.cpp)
      return {0.2, 0.95};
    case Param::AlphaNl:
      return {0.0, 0.6};
    case Param::AlphaUnld:
      return {0.8, 3.0};
    case Param::DampingRatio:
      return {0.0, 0.3};
    case Param::ContactStiffness:
      return {1e6, 1e9};
    case Param::ContactRestitution:
      return {0.05, 0.95};
    case Param::StrainRateFactor:
      return {0.7, 2.0};
  }
  return {s, s};
}

std::pair<Param, double> parse_fixed_parameter(const std::string& item) {
  const std::size_t eq = item.find('=');
  const std::string name = item.substr(0, eq);
  const auto q = param_from_name(name);
  char* end = nullptr;
  const double value = eq == std::string::npos ? 0.0 : std::strtod(item.c_str() + eq + 1, &end);
  if (!q) {
    const std::string near = nearest_name(name, param_names());
    throw InputError({}, "--fix", fmt::format("got '{}', expected NAME=VALUE with NAME one of {}{}", item,
                                              fmt::join(param_names(), ", "),
                                              near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
  }
  if (eq == std::string::npos || end == item.c_str() + eq + 1 || *end != '\0' || !std::isfinite(value) ||
      !(value >= 0.0))
    throw InputError({}, "--fix", fmt::format("got '{}', expected NAME=VALUE with VALUE a number >= 0 in {} "
                                              "(SI units)", item, param_info(*q).unit));
  return {*q, value};
}

}  // namespace stemdem
