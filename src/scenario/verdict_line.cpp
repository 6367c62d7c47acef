#include "scenario/verdict_line.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/format.hpp"
#include "physics/terrain.hpp"
#include "scenario/rules.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {

namespace {

using rules::fail;
using rules::where_of;
using toml_reader::quote;

// Below this horizontal slope [-] the ground is taken as level: it falls nowhere.
constexpr double kLevel = 1e-6;

// A computed point (a mean of node positions), to 6 digits: round-off is no news to the user.
std::string show_point(const Vec2& p) { return fmt::format("({:.6g}, {:.6g})", p.x(), p.y()); }

}  // namespace

Vec2 fitted_gradient(const HeightGrid& grid) {
  // Normal equations of z = a + b x + c y, in coordinates centred on the grid's origin so that
  // national coordinates (1e6 m) keep their digits.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int j = 0; j < grid.rows; ++j)
    for (int i = 0; i < grid.columns; ++i) {
      const double z = grid.height_of(i, j);
      if (std::isnan(z)) continue;
      const Eigen::Vector3d row(1.0, i * grid.spacing, j * grid.spacing);
      normal += row * row.transpose();
      rhs += row * z;
    }
  const Eigen::Vector3d abc = normal.ldlt().solve(rhs);
  if (!abc.allFinite()) return Vec2::Zero();  // too few vertices with data for a plane
  return {abc(1), abc(2)};
}

std::optional<GroundDescent> ground_descent(const Model& m, double x, double y) {
  double best = -std::numeric_limits<double>::infinity();
  std::optional<GroundDescent> out;
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const BodyParams& body = m.bodies[b];
    double height = std::numeric_limits<double>::quiet_NaN();
    Vec2 down = Vec2::Zero();
    std::string from;
    if (body.shape == BodyShape::Plane && body.axis.z() > 1e-6) {  // a plane that has a height
      const Vec3& p = m.body_initial_position[b];
      height = p.z() - (body.axis.x() * (x - p.x()) + body.axis.y() * (y - p.y())) / body.axis.z();
      // Its slope is (n_x, n_y) / n_z: it falls the way its normal leans.
      down = Vec2(body.axis.x(), body.axis.y()) / body.axis.z();
      from = fmt::format("plane {}", quote(body.name));
    } else if (body.shape == BodyShape::Terrain) {
      const HeightGrid& grid = m.terrains[static_cast<std::size_t>(body.terrain)];
      height = surface_height(grid, x, y);
      down = -fitted_gradient(grid);
      from = fmt::format("terrain {} (the least-squares plane of its grid)", quote(body.name));
    }
    if (std::isnan(height) || !(height > best)) continue;
    best = height;
    if (down.norm() > kLevel)
      out = GroundDescent{down.normalized(), from};
    else
      out.reset();  // the highest ground there is level
  }
  return out;
}

std::optional<VerdictRules> compile_verdict(const ScenarioSpec& spec, const Model& m) {
  const bool has_rock = std::any_of(m.bodies.begin(), m.bodies.end(),
                                    [](const BodyParams& b) { return b.rotates(); });
  if (!has_rock) return std::nullopt;  // (a [verdict] without a rock is refused by the rules)
  const std::optional<VerdictSpec>& given = spec.verdict;
  if (!given && m.node_count() == 0) return std::nullopt;
  const VerdictSpec v = given.value_or(VerdictSpec{});
  const std::string path = "verdict";
  const SourceLocation& table = v.where;
  VerdictRules r;
  r.stop_speed = v.stop_speed;
  r.stop_time = v.stop_time;

  if (m.node_count() == 0 && !v.line_point)
    fail(table, path, "line_point",
         "missing required key 'line_point' [m]: the scenario has no stems to put the "
         "structure's downhill line through, expected a point [x, y] of the line");

  // The direction: given, else the ground's under the stems (or the given point).
  Vec2 centre = Vec2::Zero();
  if (m.node_count() > 0) {
    for (NodeIndex n = 0; n < m.node_count(); ++n) centre += m.node_initial_position[n].head<2>();
    centre /= m.node_count();
  } else {
    centre = *v.line_point;
  }
  if (v.downhill_direction) {
    r.downhill = v.downhill_direction->normalized();
    r.downhill_from = "[verdict] downhill_direction";
  } else if (const auto descent = ground_descent(m, centre.x(), centre.y())) {
    r.downhill = descent->direction;
    r.downhill_from = descent->from;
  } else if (given) {
    fail(table, path, "downhill_direction",
         fmt::format("missing required key 'downhill_direction': the ground under {} is level "
                     "or absent (no plane or terrain that falls there), expected the way down "
                     "the slope [x, y]",
                     m.node_count() > 0 ? fmt::format("the stems' centre {}", show_point(centre))
                                        : fmt::format("line_point {}", show_point(centre))));
  } else {
    return std::nullopt;  // a level floor: nothing is downhill, no verdict by default
  }

  // The point: given, else the stems' most downhill point.
  if (v.line_point) {
    r.line_point = *v.line_point;
    r.line_from = "[verdict] line_point";
  } else {
    NodeIndex front = 0;
    double reach = -std::numeric_limits<double>::infinity();
    for (NodeIndex n = 0; n < m.node_count(); ++n) {
      const double along = m.node_initial_position[n].head<2>().dot(r.downhill) + m.node_radius[n];
      if (along > reach) {
        reach = along;
        front = n;
      }
    }
    r.line_point = m.node_initial_position[front].head<2>() + m.node_radius[front] * r.downhill +
                   v.line_offset.value_or(0.0) * r.downhill;
    const StemInfo& stem = m.stems[m.node_stem[front]];
    r.line_from = fmt::format("stem {} node {}", quote(stem.name), front - stem.first_node);
    if (v.line_offset) r.line_from += fmt::format(", moved {} m downhill", format_number(*v.line_offset));
  }

  // The domain: the terrain's extent, cut to the given box.
  for (const HeightGrid& grid : m.terrains) {
    r.x_min = std::max(r.x_min, grid.x0);
    r.x_max = std::min(r.x_max, grid.x_max());
    r.y_min = std::max(r.y_min, grid.y0);
    r.y_max = std::min(r.y_max, grid.y_max());
  }
  if (v.domain) {
    const std::array<double, 4>& d = *v.domain;
    const SourceLocation& where = where_of(table, v.key_where, "domain");
    if (d[0] >= r.x_max || d[1] <= r.x_min || d[2] >= r.y_max || d[3] <= r.y_min)
      fail(where, path, "domain",
           fmt::format("got [{}, {}, {}, {}], expected a box that overlaps the terrain's extent "
                       "x in [{}, {}], y in [{}, {}] m",
                       format_number(d[0]), format_number(d[1]), format_number(d[2]),
                       format_number(d[3]), format_number(r.x_min), format_number(r.x_max),
                       format_number(r.y_min), format_number(r.y_max)));
    r.x_min = std::max(r.x_min, d[0]);
    r.x_max = std::min(r.x_max, d[1]);
    r.y_min = std::max(r.y_min, d[2]);
    r.y_max = std::min(r.y_max, d[3]);
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      if (!m.bodies[b].rotates()) continue;
      const Vec3& x = m.body_initial_position[b];
      if (x.x() < r.x_min || x.x() > r.x_max || x.y() < r.y_min || x.y() > r.y_max)
        fail(where, path, "domain",
             fmt::format("rock {} starts at ({}, {}), outside the domain x in [{}, {}], y in "
                         "[{}, {}] m: expected a domain that holds every rock's start",
                         quote(m.bodies[b].name), format_number(x.x()), format_number(x.y()),
                         format_number(r.x_min), format_number(r.x_max), format_number(r.y_min),
                         format_number(r.y_max)));
    }
  }
  return r;
}

}  // namespace stemdem
