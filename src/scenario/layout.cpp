// The [[structures]] layout generator; the geometry is in layout.hpp.
#include "scenario/layout.hpp"

#include "scenario/default_scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "physics/contact_geometry.hpp"
#include "scenario/esri_grid.hpp"
#include "scenario/rules.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {

namespace {

using rules::fail;
using rules::where_of;
using toml_reader::quote;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The lowest z >= z_from at which the distance from (x, y, z) to triangle abc is >= r, given that
// it is < r at z_from: the distance is convex in z, so the points closer than r are one interval
// of z, whose upper end this bisects for (above every corner by r it is far enough).
double clear_of_triangle(double x, double y, double z_from, double r, const Vec3& a, const Vec3& b,
                         const Vec3& c) {
  auto distance = [&](double z) {
    const Vec3 p(x, y, z);
    return (p - closest_on_triangle(p, a, b, c).point).norm();
  };
  double lo = z_from, hi = std::max({z_from, a.z(), b.z(), c.z()}) + r;
  for (int k = 0; k < 200 && hi > lo; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (distance(mid) >= r ? hi : lo) = mid;
  }
  return hi;
}

double terrain_resting_height(const HeightGrid& grid, double x, double y, double r) {
  double z = surface_height(grid, x, y);
  if (std::isnan(z)) return kNaN;
  const CellRange cells = cells_under(grid, Vec3(x - r, y - r, 0.0), Vec3(x + r, y + r, 0.0));
  // Each triangle closer than r pushes z past its interval; z only rises, so this ends. Far from
  // the origin (a terrain at z = 9e18 m) the rise can round to nothing while the distance stays
  // short of r: a pass that raises nothing ends it then too (it looped forever).
  for (bool moved = true; moved;) {
    moved = false;
    for (int j = cells.j_lo; j <= cells.j_hi; ++j)
      for (int i = cells.i_lo; i <= cells.i_hi; ++i)
        for (int half = 0; half < 2; ++half) {
          Vec3 a, b, c;
          if (!triangle_corners(grid, 2 * (j * grid.cell_columns() + i) + half, a, b, c)) continue;
          const Vec3 p(x, y, z);
          if ((p - closest_on_triangle(p, a, b, c).point).norm() >= r) continue;
          const double raised = clear_of_triangle(x, y, z, r, a, b, c);
          if (raised == z) continue;  // rounded to nothing
          z = raised;
          moved = true;
        }
  }
  return z;
}

// The lowest line z0 + b u above every (u_k, g_k) at u_c (u ascending, u_0 <= u_c <= u_n): the
// upper hull's edge over u_c, through two of the points. Returns b.
double resting_slope(const std::vector<double>& u, const std::vector<double>& g, double u_c) {
  double best = std::numeric_limits<double>::infinity(), best_slope = 0.0;
  double scale = 0.0;
  for (double v : g) scale = std::max(scale, std::abs(v));
  const double tol = 1e-12 * std::max(1.0, scale);
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = i + 1; j < u.size(); ++j) {
      if (u[i] > u_c || u[j] < u_c) continue;
      const double slope = (g[j] - g[i]) / (u[j] - u[i]);
      const double z0 = g[i] - slope * u[i];
      bool above = true;
      for (std::size_t k = 0; k < u.size() && above; ++k) above = z0 + slope * u[k] >= g[k] - tol;
      if (above && z0 + slope * u_c < best) {
        best = z0 + slope * u_c;
        best_slope = slope;
      }
    }
  if (std::isfinite(best)) return best_slope;
  return (g.back() - g.front()) / (u.back() - u.front());  // round-off left no pair: the chord
}

// One structure's expansion, with where its keys were written for the messages.
class Expander {
 public:
  Expander(const ScenarioSpec& spec, ScenarioSpec& out, const StructureSpec& s, std::size_t index)
      : spec_(spec), out_(out), s_(s), path_(fmt::format("structures[{}]", index)) {}

  void run() {
    check_keys();
    find_ground();
    downhill_ = downhill();
    contour_ = Vec2(-downhill_.y(), downhill_.x());
    const double angle = s_.angle * std::numbers::pi / 180.0;
    axis_ = contour_ * std::cos(angle) + downhill_ * std::sin(angle);
    // Across the axis, on the downhill side.
    stump_side_ = Vec2(-axis_.y(), axis_.x());
    if (stump_side_.dot(downhill_) < 0.0) stump_side_ = stump_side_ * -1.0;
    check_spacing(angle);
    for (int i = 0; i < *s_.log_count; ++i) add_log(i);
  }

 private:
  [[noreturn]] void fail_at(std::string_view key, const std::string& message) const {
    fail(where_of(s_.where, s_.key_where, key), path_, key, message);
  }
  [[noreturn]] void fail_missing(std::string_view key, const std::string& message) const {
    fail(s_.where, path_, key, message);
  }

  int stump_count() const {
    return !s_.stump_offsets.empty() ? static_cast<int>(s_.stump_offsets.size())
                                     : s_.stumps_per_log.value_or(2);
  }
  double butt_radius() const { return 0.5 * (s_.diameter ? *s_.diameter : *s_.butt_diameter); }
  double top_radius() const { return 0.5 * (s_.diameter ? *s_.diameter : *s_.top_diameter); }

  // The rules across the keys of the entry (each key's own range is the parser's).
  void check_keys() const {
    std::vector<std::string> materials;
    for (const MaterialSpec& m : spec_.materials) materials.push_back(m.name);
    if (std::find(materials.begin(), materials.end(), s_.material) == materials.end())
      rules::fail_unknown(where_of(s_.where, s_.key_where, "material"), path_, "material",
                          "material", s_.material, materials);
    if (s_.diameter && (s_.butt_diameter || s_.top_diameter)) {
      const std::string_view other = s_.butt_diameter ? "butt_diameter" : "top_diameter";
      rules::fail_both(s_.where, path_,
                       {"diameter", format_number(*s_.diameter), s_.key_where.find("diameter")},
                       {other, format_number(s_.butt_diameter ? *s_.butt_diameter : *s_.top_diameter),
                        s_.key_where.find(other)},
                       "give 'diameter', or 'butt_diameter' and 'top_diameter' for a taper");
    }
    if (!s_.diameter && !(s_.butt_diameter && s_.top_diameter))
      fail_missing(s_.butt_diameter ? "top_diameter" : s_.top_diameter ? "butt_diameter" : "diameter",
                   "missing required key 'diameter' [m], or 'butt_diameter' and 'top_diameter' [m] "
                   "for a taper");
    if (*s_.log_count > 1 && !s_.spacing)
      fail_missing("spacing", fmt::format("missing required key 'spacing' [m] for {} logs (the "
                                          "horizontal distance up the slope between their centres)",
                                          *s_.log_count));
    if (!s_.stump_offsets.empty() && s_.stumps_per_log &&
        *s_.stumps_per_log != static_cast<int>(s_.stump_offsets.size()))
      fail_at("stumps_per_log",
              fmt::format("got {} with {} stump_offsets, expected as many stumps as offsets (or "
                          "only one of the two keys)",
                          *s_.stumps_per_log, s_.stump_offsets.size()));
    for (std::size_t k = 0; k < s_.stump_offsets.size(); ++k)
      if (!(std::abs(s_.stump_offsets[k]) <= 0.5 * s_.log_length))
        fail_at("stump_offsets",
                fmt::format("got {} m at [{}], expected offsets along the log from its centre within "
                            "+-log_length / 2 = +-{} m",
                            format_number(s_.stump_offsets[k]), k, format_number(0.5 * s_.log_length)));
    const bool stumps = stump_count() > 0;
    const bool anchored = s_.stump_kind == StumpKind::Anchored;
    if (stumps && !s_.stump_diameter)
      fail_missing("stump_diameter", "missing required key 'stump_diameter' [m] (the structure has stumps)");
    if (stumps && !s_.stump_height)
      fail_missing("stump_height", "missing required key 'stump_height' [m], the stumps' top above the ground");
    if (stumps && anchored && !s_.anchor)
      fail_missing("anchor",
                   "missing required key 'anchor' for anchored stumps: a table { stiffness = ..., "
                   "yield_moment = ..., failure_rotation = ... } (as in [[anchors]]), or stump_kind "
                   "= \"rigid\"");
    if (s_.anchor && (!anchored || !stumps))
      fail_at("anchor", !stumps ? "got an anchor for a structure without stumps, expected no 'anchor'"
                                : "got an anchor for rigid stumps (fixed cylinders), expected no "
                                  "'anchor' (only anchored stumps have roots)");
    if (s_.stump_material && stumps && anchored) {
      std::vector<std::string> names = materials;
      if (std::find(names.begin(), names.end(), *s_.stump_material) == names.end())
        rules::fail_unknown(where_of(s_.where, s_.key_where, "stump_material"), path_,
                            "stump_material", "material", *s_.stump_material, names);
    }
    const bool tied = s_.attachment != AttachmentKind::None;
    const std::string_view how = name_of(kAttachmentKindNames, s_.attachment);
    if (tied && !stumps)
      fail_at("attachment", fmt::format("got \"{}\" for a structure without stumps, expected \"none\" "
                                        "(a log end is tied to its nearest stump)", how));
    if (tied && !s_.attachment_stiffness)
      fail_missing("attachment_stiffness",
                   fmt::format("missing required key 'attachment_stiffness' [N/m] for attachment = \"{}\"", how));
    if (tied && !s_.attachment_breaking_force)
      fail_missing("attachment_breaking_force",
                   fmt::format("missing required key 'attachment_breaking_force' [N] for attachment = \"{}\"", how));
    for (const std::string_view key : {"attachment_stiffness", "attachment_breaking_force"})
      if (!tied && s_.key_where.find(key) != nullptr)
        fail_at(key, fmt::format("got '{}' with attachment = \"none\", expected no '{}' (it is "
                                 "only for attachment = \"cable\" or \"pin\")",
                                 key, key));
  }

  void find_ground() {
    std::vector<std::string> grounds;
    std::optional<std::size_t> found;
    for (std::size_t k = 0; k < spec_.bodies.size(); ++k) {
      const BodySpec& b = spec_.bodies[k];
      if (b.shape != BodyShapeSpec::Plane && b.shape != BodyShapeSpec::Terrain) continue;
      grounds.push_back(b.name);
      if (s_.ground ? b.name == *s_.ground : !found.has_value()) found = k;
      else if (!s_.ground)
        fail_missing("ground",
                     fmt::format("missing required key 'ground': the scenario has more than one "
                                 "plane or terrain ({}), expected the name of the one the logs lie on",
                                 toml_reader::join_names(grounds, true)));
    }
    if (!found && s_.ground)
      rules::fail_unknown(where_of(s_.where, s_.key_where, "ground"), path_, "ground",
                          "plane or terrain body", *s_.ground, grounds);
    if (!found)
      fail_at("position", "got no ground, expected a [[bodies]] entry of shape \"plane\" or "
                          "\"terrain\" for the logs to lie on");
    const BodySpec& b = spec_.bodies[*found];
    ground_name_ = b.name;
    if (b.shape == BodyShapeSpec::Terrain) {
      ground_.grid = read_terrain_grid(b, *found);
      return;
    }
    if (!b.normal) throw std::logic_error("a plane without a normal");
    Vec3 n = b.normal->normalized();
    if (!(n.z() > 1e-6))
      fail_at("ground", fmt::format("got plane {} whose normal {} does not point up, expected a "
                                    "ground facing up (normal with z > 0)",
                                    quote(b.name), toml_reader::show_vec3(*b.normal)));
    ground_.point = b.position;
    ground_.normal = n;
  }

  Vec2 downhill() const {
    Vec2 d;
    if (s_.downhill) {
      d = Vec2((*s_.downhill)[0], (*s_.downhill)[1]);
    } else if (ground_.grid) {
      const double h = ground_.grid->spacing;
      const double x = s_.position[0], y = s_.position[1];
      d = Vec2(-(ground_height(ground_, x + h, y) - ground_height(ground_, x - h, y)) / (2 * h),
               -(ground_height(ground_, x, y + h) - ground_height(ground_, x, y - h)) / (2 * h));
      if (std::isnan(d.x()) || std::isnan(d.y()))
        fail_at("position",
                fmt::format("got ({}, {}), not over terrain {} (within one cell of it), expected "
                            "the lowest log's centre over the grid (or give 'downhill')",
                            format_number(x), format_number(y), quote(ground_name_)));
    } else {
      d = Vec2(ground_.normal.x(), ground_.normal.y());
    }
    const double norm = std::hypot(d.x(), d.y());
    if (!(norm > 1e-9))
      fail_at("position", fmt::format("the ground {} is level at the structure's position, expected "
                                      "a slope or a 'downhill' direction [x, y]",
                                      quote(ground_name_)));
    return d * (1.0 / norm);
  }

  void check_spacing(double angle) const {
    if (*s_.log_count < 2) return;
    const double r_log = std::max(butt_radius(), top_radius());
    const double r_stump = stump_count() > 0 ? 0.5 * *s_.stump_diameter : 0.0;
    const double across = *s_.spacing * std::cos(angle);
    if (!(across > 2.0 * r_log + 2.0 * r_stump))
      fail_at("spacing",
              fmt::format("got {} m: the logs' axes are {} m apart across them (spacing x "
                          "cos(angle)), expected more than 2 x (log radius {} m + stump radius {} m) "
                          "= {} m so that logs and stumps do not overlap",
                          format_number(*s_.spacing), format_number(across), format_number(r_log),
                          format_number(r_stump), format_number(2.0 * (r_log + r_stump))));
  }

  double resting(const Vec2& p, double r, std::string_view what) const {
    const double z = resting_height(ground_, p.x(), p.y(), r);
    if (ground_.grid && (std::isnan(z) || has_missing_data_near(*ground_.grid, p.x(), p.y(), r)))
      fail_at("position",
              fmt::format("{} at ({}, {}) is not over terrain {} with data (its grid covers x in "
                          "[{}, {}], y in [{}, {}] m), expected the structure over the grid",
                          what, format_number(p.x()), format_number(p.y()), quote(ground_name_),
                          format_number(ground_.grid->x0), format_number(ground_.grid->x_max()),
                          format_number(ground_.grid->y0), format_number(ground_.grid->y_max())));
    return z;
  }

  StemSpec stem_spec(const std::string& name, const std::string& material, const Vec3& start,
                     const Vec3& end, int segments) const {
    StemSpec st;
    st.name = name;
    st.material = material;
    st.start = start;
    st.end = end;
    st.segments = segments;
    st.where = s_.where;
    // Messages about a generated stem point at the structure's keys.
    if (const auto* w = s_.key_where.find("material")) st.key_where.add("material", *w);
    if (const auto* w = s_.key_where.find("position")) st.key_where.add("start", *w);
    return st;
  }

  void add_log(int i) {
    const double length = s_.log_length;
    const int segments = std::max(1, static_cast<int>(std::lround(length / s_.segment_length)));
    const double r0 = butt_radius(), r1 = top_radius();
    const Vec2 centre =
        Vec2(s_.position[0], s_.position[1]) + downhill_ * (-i * s_.spacing.value_or(0.0));
    const std::string log_name = fmt::format("{}_log{}", s_.name, i + 1);
    // Mass centre of the frustum, along the axis from the butt, as a fraction of the length.
    const double centroid = (r0 * r0 + 2 * r0 * r1 + 3 * r1 * r1) / (4 * (r0 * r0 + r0 * r1 + r1 * r1));
    std::vector<double> u(static_cast<std::size_t>(segments) + 1), g(u.size()), r(u.size());
    for (int k = 0; k <= segments; ++k) r[k] = r0 + (r1 - r0) * k / segments;
    double slope = 0.0, horizontal = length;
    auto rest = [&] {
      horizontal = length / std::sqrt(1.0 + slope * slope);
      for (int k = 0; k <= segments; ++k) {
        u[k] = (static_cast<double>(k) / segments - 0.5) * horizontal;
        g[k] = resting(centre + axis_ * u[k], r[k], fmt::format("node {} of log {}", k, i + 1));
      }
    };
    for (int iteration = 0; iteration < 100; ++iteration) {
      rest();
      const double next = resting_slope(u, g, (centroid - 0.5) * horizontal);
      const bool converged = std::abs(next - slope) <= 1e-13 * (1.0 + std::abs(slope));
      slope = next;
      if (converged) break;
    }
    rest();
    double z0 = -std::numeric_limits<double>::infinity();
    for (int k = 0; k <= segments; ++k) z0 = std::max(z0, g[k] - slope * u[k]);
    auto axis_point = [&](double uu) {
      const Vec2 p = centre + axis_ * uu;
      return Vec3(p.x(), p.y(), z0 + slope * uu);
    };
    StemSpec log = stem_spec(log_name, s_.material, axis_point(u.front()), axis_point(u.back()), segments);
    if (r0 == r1) {
      log.diameter = 2 * r0;
    } else {
      log.base_diameter = 2 * r0;
      log.top_diameter = 2 * r1;
    }
    out_.stems.push_back(log);

    // Stumps, and where each stands (for the attachments).
    const int count = stump_count();
    if (count == 0) return;
    const double r_s = 0.5 * *s_.stump_diameter;
    struct Stump {
      std::string name;
      Vec3 base, top;  // [m] axis ends
      int segments = 0;
    };
    std::vector<Stump> stumps;
    for (int j = 0; j < count; ++j) {
      const double offset = !s_.stump_offsets.empty() ? s_.stump_offsets[static_cast<std::size_t>(j)]
                                                      : length * ((j + 0.5) / count - 0.5);
      const double u_f = offset / length * horizontal;
      double delta = 0.0;
      for (int k = 0; k < segments; ++k) {
        const double e = std::max({0.0, u[k] - u_f, u_f - u[k + 1]});
        const double reach = 0.5 * (r[k] + r[k + 1]) + r_s;
        if (reach > e) delta = std::max(delta, std::sqrt(reach * reach - e * e));
      }
      const Vec2 p = centre + axis_ * u_f + stump_side_ * delta;
      const std::string what = fmt::format("stump {} of log {}", j + 1, i + 1);
      const double ground_z = ground_height(ground_, p.x(), p.y());
      const double base_z = s_.stump_kind == StumpKind::Anchored ? resting(p, r_s, what) : ground_z - r_s;
      if (std::isnan(ground_z)) resting(p, r_s, what);  // reports it
      const double top_z = ground_z + *s_.stump_height;
      const double axis_z = z0 + slope * u_f;
      if (!(top_z >= axis_z && top_z > base_z))
        fail_at("stump_height",
                fmt::format("got {} m: the top of {} would be at z = {} m, below the log's axis "
                            "(z = {} m there), expected a stump that reaches at least {} m above "
                            "the ground so that the log rests against its side",
                            format_number(*s_.stump_height), what, format_number(top_z),
                            format_number(axis_z), format_number(std::max(axis_z, base_z) - ground_z)));
      Stump st;
      st.name = fmt::format("{}_stump{}_{}", s_.name, i + 1, j + 1);
      st.base = Vec3(p.x(), p.y(), base_z);
      st.top = Vec3(p.x(), p.y(), top_z);
      st.segments = std::max(1, static_cast<int>(std::lround((top_z - base_z) / s_.segment_length)));
      stumps.push_back(st);
      if (s_.stump_kind == StumpKind::Anchored) {
        out_.stems.push_back(stem_spec(st.name, s_.stump_material.value_or(s_.material), st.base,
                                       st.top, st.segments));
        out_.stems.back().diameter = *s_.stump_diameter;
        AnchorSpec a = *s_.anchor;
        a.node.stem = st.name;
        a.node.node = 0;
        a.node.where = s_.where;
        a.where = s_.where;
        if (const auto* w = s_.key_where.find("anchor")) a.node.key_where.add("node", *w);
        out_.anchors.push_back(a);
      } else {
        BodySpec b;
        b.name = st.name;
        b.shape = BodyShapeSpec::Cylinder;
        b.material = s_.stump_material.value_or(s_.material);
        b.position = 0.5 * (st.base + st.top);
        b.axis = Vec3::UnitZ();
        b.radius = r_s;
        b.length = top_z - base_z;
        b.motion = BodyMotionSpec::Fixed;
        b.where = s_.where;
        out_.bodies.push_back(b);
      }
    }
    if (s_.attachment == AttachmentKind::None) return;
    // Each end of the log to its nearest stump (horizontally): a node of an anchored stump at
    // about the end's height, or the point of a rigid stump's axis at that height.
    for (const int end : {0, segments}) {
      const Vec3 x = axis_point(u[end]);
      std::size_t nearest = 0;
      for (std::size_t j = 1; j < stumps.size(); ++j)
        if ((stumps[j].base - x).head<2>().norm() < (stumps[nearest].base - x).head<2>().norm()) nearest = j;
      const Stump& st = stumps[nearest];
      CableSpec c;
      c.node.stem = log_name;
      c.node.node = end;
      c.node.where = s_.where;
      c.where = s_.where;
      c.stiffness = *s_.attachment_stiffness;
      c.breaking_force = *s_.attachment_breaking_force;
      c.bilateral = s_.attachment == AttachmentKind::Pin;
      const double height = std::clamp(x.z(), st.base.z(), st.top.z());
      if (s_.stump_kind == StumpKind::Anchored) {
        NodeSelectorSpec to;
        to.stem = st.name;
        to.node = static_cast<int>(std::lround((height - st.base.z()) / (st.top.z() - st.base.z()) * st.segments));
        to.key_prefix = "to_";
        to.where = s_.where;
        c.to = to;
      } else {
        c.anchor_point = Vec3(st.base.x(), st.base.y(), height);
      }
      if (const auto* w = s_.key_where.find("attachment")) c.key_where.add("stiffness", *w);
      out_.cables.push_back(c);
    }
  }

  const ScenarioSpec& spec_;
  ScenarioSpec& out_;
  const StructureSpec& s_;
  std::string path_;
  LayoutGround ground_;
  std::string ground_name_;
  Vec2 downhill_, contour_, axis_, stump_side_;
};

}  // namespace

HeightGrid read_terrain_grid(const BodySpec& s, std::size_t index) {
  const std::optional<std::string_view> built_in = built_in_file(s.grid_path);
  const std::string text = built_in ? std::string(*built_in)
                                    : toml_reader::read_text_file(
                                          s.grid_path, "ESRI grid", "an ESRI ASCII grid file (.asc)",
                                          where_of(s.where, s.key_where, "grid"),
                                          fmt::format("bodies[{}].grid", index));
  HeightGrid grid = parse_esri_grid(text, s.grid_path);
  grid.x0 += s.position.x();
  grid.y0 += s.position.y();
  for (double& h : grid.height) h += s.position.z();
  return grid;
}

double ground_height(const LayoutGround& ground, double x, double y) {
  if (ground.grid) return surface_height(*ground.grid, x, y);
  const Vec3& n = ground.normal;
  return ground.point.z() - (n.x() * (x - ground.point.x()) + n.y() * (y - ground.point.y())) / n.z();
}

double resting_height(const LayoutGround& ground, double x, double y, double r) {
  if (ground.grid) return terrain_resting_height(*ground.grid, x, y, r);
  return ground_height(ground, x, y) + r / ground.normal.z();
}

ScenarioSpec expand_structures(const ScenarioSpec& spec) {
  ScenarioSpec out = spec;
  out.structures.clear();
  for (std::size_t k = 0; k < spec.structures.size(); ++k) {
    const StructureSpec& s = spec.structures[k];
    for (std::size_t j = 0; j < k; ++j)
      if (spec.structures[j].name == s.name)
        fail(where_of(s.where, s.key_where, "name"), fmt::format("structures[{}]", k), "name",
             fmt::format("got {}, already the name of structures[{}], expected a unique name",
                         quote(s.name), j));
    Expander(spec, out, s, k).run();
  }
  return out;
}

}  // namespace stemdem
