#pragma once
// Where a rock's verdict is judged (docs/model.md section 12): the structure's downhill line and
// the thresholds of [verdict] (scenario/spec.hpp: VerdictSpec), resolved once on the compiled
// model. The line runs across the slope, perpendicular to the horizontal downhill direction d,
// through the point p0; a centre x is past it when (x_h - p0) . d > 0 (x_h: its horizontal part).
//   d:  [verdict] downhill_direction, else the ground's steepest descent under the stems:
//       a plane of unit normal n falls along (n_x, n_y); a terrain along -grad of the
//       least-squares plane z = a + b x + c y through its grid's vertices, -(b, c).
//   p0: [verdict] line_point, else the stems' most downhill point at the start: the node that
//       maximises x_n . d + r_n (its position and radius), moved to x_n + r_n d, then
//       line_offset along d.
// The domain is the terrain grid's horizontal extent, cut to [verdict] domain when given.
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/types.hpp"
#include "physics/model.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

struct VerdictRules {
  double stop_speed = 0.5;        // [m/s] a rock slower than this is at rest
  double stop_time = 1.0;         // [s] at rest this long: stopped
  Vec2 downhill = Vec2::UnitX();  // unit, horizontal
  Vec2 line_point = Vec2::Zero(); // [m] a point of the line
  // [m] the domain; infinite bounds: none that way.
  double x_min = -std::numeric_limits<double>::infinity();
  double x_max = std::numeric_limits<double>::infinity();
  double y_min = -std::numeric_limits<double>::infinity();
  double y_max = std::numeric_limits<double>::infinity();
  std::string downhill_from;  // what gave the direction: "plane 'slope'", "[verdict] downhill_direction"
  std::string line_from;      // what gave the point: "stem 'log' node 0", "[verdict] line_point"

  bool bounded() const {
    return std::isfinite(x_min) || std::isfinite(x_max) || std::isfinite(y_min) || std::isfinite(y_max);
  }
  // [m] how far the horizontal point (x, y) is past the line, downhill (< 0: upslope of it).
  double downhill_distance(double x, double y) const {
    return (Vec2(x, y) - line_point).dot(downhill);
  }
};

// The rules of a scenario, or none: none without a rock; none without stems unless [verdict] is
// given; none when [verdict] is absent and no ground falls (a level floor). With [verdict],
// InputError (at its keys) when the line cannot be placed: no direction, no stems and no
// line_point, a domain off the terrain, a rock that starts outside the domain.
std::optional<VerdictRules> compile_verdict(const ScenarioSpec& spec, const Model& model);

// The horizontal steepest descent of the ground under (x, y) (unit), and what gave it; none when
// the highest ground there is level or there is none.
struct GroundDescent {
  Vec2 direction = Vec2::UnitX();
  std::string from;
};
std::optional<GroundDescent> ground_descent(const Model& model, double x, double y);

// The least-squares plane z = a + b x + c y through the vertices of a grid that have data:
// returns (b, c), its gradient.
Vec2 fitted_gradient(const HeightGrid& grid);

}  // namespace stemdem
