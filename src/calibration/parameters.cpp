#include "calibration/parameters.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
#include <system_error>

#include "core/error.hpp"
#include "core/format.hpp"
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

namespace {

// A unit a --fix value may carry: value [unit] = value * 10^exponent [SI].
struct FixUnit {
  std::string_view name;
  int exponent;
};

// What a --fix value may be: the units it may be written in (the first is SI) and the range it
// must be in [SI]. The dimensional ranges are wide plausibility bounds for wood stems (1000x
// around the literature, which catches a value given in GPa or MPa without its unit), the others
// those of the scenario file (docs/scenario.md).
struct FixRule {
  std::vector<FixUnit> units;  // empty: dimensionless, no unit
  double lo, hi;
  bool lo_open, hi_open;
  std::string_view example;  // a valid item with a unit, for messages
};

FixRule fix_rule(Param p) {
  const std::vector<FixUnit> stress = {{"Pa", 0}, {"kPa", 3}, {"MPa", 6}, {"GPa", 9}};
  const std::vector<FixUnit> stiffness = {{"N/m", 0}, {"N/mm", 3}, {"kN/m", 3}, {"kN/mm", 6}, {"MN/m", 6}};
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (p) {
    case Param::YoungsModulus:
      return {stress, 1e8, 1e11, false, false, "youngs_modulus=12GPa"};
    case Param::ElasticLimit:
      return {stress, 1e5, 1e9, false, false, "elastic_limit=30MPa"};
    case Param::ModulusOfRupture:
      return {stress, 1e5, 1e9, false, false, "modulus_of_rupture=52MPa"};
    case Param::AlphaNl:
      return {{}, 0.0, 1.0, false, true, "alpha_nl=0.25"};
    case Param::AlphaUnld:
      return {{}, 0.0, inf, true, false, "alpha_unld=1.2"};
    case Param::DampingRatio:
      return {{}, 0.0, 1.0, false, false, "damping_ratio=0.05"};
    case Param::ContactStiffness:
      return {stiffness, 1e3, 1e12, false, false, "contact_stiffness=50MN/m"};
    case Param::ContactRestitution:
      return {{}, 0.0, 1.0, true, false, "contact_restitution=0.5"};
    case Param::StrainRateFactor:
      return {{}, 0.0, 10.0, true, false, "strain_rate_factor=1.2"};
  }
  return {};
}

bool in_rule_range(const FixRule& r, double v) {
  return (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
}

// "in [0.1, 100] GPa", "> 0", "in [0, 1)": the range in the parameter's display unit.
std::string rule_range_text(const FixRule& r, const ParamInfo& info) {
  const double scale = info.display_scale;
  const std::string unit = info.display_unit == "-" ? "" : fmt::format(" {}", info.display_unit);
  if (std::isinf(r.hi))
    return fmt::format("{} {:g}{}", r.lo_open ? ">" : ">=", r.lo * scale, unit);
  return fmt::format("in {}{:g}, {:g}{}{}", r.lo_open ? "(" : "[", r.lo * scale, r.hi * scale,
                     r.hi_open ? ")" : "]", unit);
}

std::string unit_list(const FixRule& r) {
  std::vector<std::string> names;
  for (const FixUnit& u : r.units) names.emplace_back(u.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

// The number `text` [unit with that exponent] in SI, the decimal exponent shifted in the text so
// that 12.5MPa is the double nearest 1.25e7 (12.5 * 1e6 need not be). nullopt: not a number.
std::optional<double> number_in_si(std::string_view text, int exponent) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  double raw = 0.0;
  const auto parsed = std::from_chars(text.data(), text.data() + text.size(), raw);
  if (parsed.ec != std::errc() || parsed.ptr != text.data() + text.size() || !std::isfinite(raw))
    return std::nullopt;
  if (exponent == 0) return raw;
  std::string_view mantissa = text;
  long long e10 = 0;
  if (const std::size_t e = text.find_first_of("eE"); e != std::string_view::npos) {
    mantissa = text.substr(0, e);
    std::string_view digits = text.substr(e + 1);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto p = std::from_chars(digits.data(), digits.data() + digits.size(), e10);
    if (p.ec != std::errc() || p.ptr != digits.data() + digits.size() || std::abs(e10) > 100000)
      return raw * std::pow(10.0, exponent);
  }
  const std::string shifted = fmt::format("{}e{}", mantissa, e10 + exponent);
  double si = 0.0;
  const auto p = std::from_chars(shifted.data(), shifted.data() + shifted.size(), si);
  if (p.ec != std::errc() || p.ptr != shifted.data() + shifted.size()) return std::nullopt;
  return si;
}

// The user's item for messages, shortened: what they typed may be anything.
std::string shown(const std::string& item) {
  constexpr std::size_t kMax = 60;
  std::string out;
  for (const char c : item.substr(0, kMax)) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  if (item.size() > kMax) out += "...";
  return out;
}

}  // namespace

std::pair<Param, double> parse_fixed_parameter(const std::string& item) {
  const std::string given = shown(item);
  const std::size_t eq = item.find('=');
  const std::string name = item.substr(0, eq);
  const auto q = param_from_name(name);
  if (!q) {
    const std::string near = nearest_name(name, param_names());
    throw InputError({}, "--fix", fmt::format("got '{}', expected NAME=VALUE with NAME one of {}{}", given,
                                              fmt::join(param_names(), ", "),
                                              near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
  }
  const ParamInfo& info = param_info(*q);
  const FixRule rule = fix_rule(*q);
  const std::string units =
      rule.units.empty() ? std::string(" (dimensionless, no unit)")
                         : fmt::format(" in {} or with a unit: {}", info.unit, unit_list(rule));
  if (eq == std::string::npos || eq + 1 == item.size())
    throw InputError({}, "--fix", fmt::format("got '--fix {}', expected NAME=VALUE with VALUE a number{} "
                                              "(for example --fix {})", given, units, rule.example));
  // The number, then blanks, then the unit (12GPa, 12 GPa, 1.2e10).
  const std::string_view value = std::string_view(item).substr(eq + 1);
  std::size_t unit_at = value.size();
  while (unit_at > 0 && std::isalpha(static_cast<unsigned char>(value[unit_at - 1])) != 0) --unit_at;
  // 'N/mm': the unit may hold a slash between letters.
  while (unit_at > 1 && value[unit_at - 1] == '/' && std::isalpha(static_cast<unsigned char>(value[unit_at - 2])) != 0) {
    --unit_at;
    while (unit_at > 0 && std::isalpha(static_cast<unsigned char>(value[unit_at - 1])) != 0) --unit_at;
  }
  // 1e9 or 1.5E6 ends with a digit; "abc", "inf", "nan" have no digit before their letters:
  // they are read whole as a number (and refused).
  std::string_view number = value.substr(0, unit_at), unit = value.substr(unit_at);
  while (!number.empty() && (number.back() == ' ' || number.back() == '\t')) number.remove_suffix(1);
  if (number.empty() || number.back() == 'e' || number.back() == 'E') {
    number = value;  // no digits before the letters: not a number with a unit
    unit = {};
  }
  int exponent = 0;
  if (!unit.empty()) {
    const auto u = std::find_if(rule.units.begin(), rule.units.end(),
                                [&](const FixUnit& f) { return f.name == unit; });
    if (u == rule.units.end()) {
      std::string hint;
      for (const FixUnit& f : rule.units)
        if (f.name.size() == unit.size() &&
            std::equal(unit.begin(), unit.end(), f.name.begin(), [](char a, char b) {
              return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
            }))
          hint = fmt::format(" (units are case-sensitive: did you mean '{}'?)", f.name);
      throw InputError({}, "--fix", fmt::format(
          "got '--fix {}' with the unit '{}', expected {}{}", given, shown(std::string(unit)),
          rule.units.empty() ? fmt::format("a number without a unit: {} is dimensionless", name)
                             : fmt::format("one of the units {} of {} (for example --fix {})",
                                           unit_list(rule), name, rule.example),
          hint));
    }
    exponent = u->exponent;
  }
  const auto si = number_in_si(number, exponent);
  if (!si)
    throw InputError({}, "--fix", fmt::format("got '--fix {}': '{}' is not a finite number, expected NAME=VALUE "
                                              "with VALUE a number{} (for example --fix {})",
                                              given, shown(std::string(number)), units, rule.example));
  if (!in_rule_range(rule, *si)) {
    const bool dimensional = !rule.units.empty();
    std::string hint;
    if (dimensional && unit.empty()) {
      // A value meant in the display unit: say how to write it.
      const double meant = *si / info.display_scale;
      hint = in_rule_range(rule, meant)
                 ? fmt::format("; a value without a unit is in {}: for {} {} write --fix {}={}{}", info.unit,
                               shown(std::string(number)), info.display_unit, name, shown(std::string(number)),
                               info.display_unit)
                 : fmt::format("; a value without a unit is in {} (check the units; for example --fix {})",
                               info.unit, rule.example);
    } else if (dimensional) {
      hint = fmt::format(" (check the unit; for example --fix {})", rule.example);
    }
    throw InputError({}, "--fix", fmt::format("got '--fix {}'{}, expected {} ({}) {}{}", given,
                                              dimensional ? fmt::format(", that is {} {}", format_number(*si), info.unit)
                                                          : std::string(),
                                              name, info.symbol, rule_range_text(rule, info), hint));
  }
  return {*q, *si};
}

}  // namespace stemdem
