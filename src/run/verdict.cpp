#include "run/verdict.hpp"

#include <algorithm>
#include <cmath>

namespace stemdem {

namespace {

bool outside(const VerdictRules& r, const Vec3& x) {
  return x.x() < r.x_min || x.x() > r.x_max || x.y() < r.y_min || x.y() > r.y_max;
}

// The fraction in (0, 1] of the straight path from a (inside the domain) to b (outside) at which
// it meets the first bound that b breaks.
double exit_fraction(const VerdictRules& r, const Vec3& a, const Vec3& b) {
  double f = 1.0;
  auto bound = [&](double from, double to, double limit) {
    f = std::min(f, (limit - from) / (to - from));
  };
  if (b.x() < r.x_min) bound(a.x(), b.x(), r.x_min);
  if (b.x() > r.x_max) bound(a.x(), b.x(), r.x_max);
  if (b.y() < r.y_min) bound(a.y(), b.y(), r.y_min);
  if (b.y() > r.y_max) bound(a.y(), b.y(), r.y_max);
  return f;
}

}  // namespace

RockVerdict judge_rock(const std::vector<double>& time, const std::vector<Vec3>& position,
                       const std::vector<Vec3>& velocity, const VerdictRules& r) {
  RockVerdict v;
  const std::size_t rows = std::min({time.size(), position.size(), velocity.size()});
  if (rows == 0) return v;
  const std::size_t last = rows - 1;
  v.final_position = position[last];
  v.final_speed = velocity[last].norm();
  v.upslope_distance = -r.downhill_distance(position[last].x(), position[last].y());

  // Passed or left the domain: the first row past the line or outside.
  for (std::size_t k = 0; k < rows; ++k) {
    const Vec3& x = position[k];
    const double s = r.downhill_distance(x.x(), x.y());
    const bool out = outside(r, x);
    if (!out && !(s > 0.0)) continue;
    if (k == 0) {  // it starts there: decided at once
      v.outcome = out ? RockOutcome::LeftDomain : RockOutcome::Passed;
      (out ? v.exit_time : v.crossing_time) = v.decided_time = time[0];
      return v;
    }
    const Vec3& before = position[k - 1];
    const double s_before = r.downhill_distance(before.x(), before.y());
    const double cross = s > 0.0 ? (0.0 - s_before) / (s - s_before) : 2.0;  // 2: not crossed
    const double leave = out ? exit_fraction(r, before, x) : 2.0;
    const double dt = time[k] - time[k - 1];
    if (cross <= leave) {
      v.outcome = RockOutcome::Passed;
      v.crossing_time = v.decided_time = time[k - 1] + cross * dt;
    } else {
      v.outcome = RockOutcome::LeftDomain;
      v.exit_time = v.decided_time = time[k - 1] + leave * dt;
    }
    return v;
  }

  // At rest to the end: the last run of slow rows.
  v.decided_time = time[last];
  if (!(v.final_speed < r.stop_speed)) return v;  // undecided: moving at the end
  std::size_t rest = last;
  while (rest > 0 && velocity[rest - 1].norm() < r.stop_speed) --rest;
  // Row times are sums of steps: a rest of exactly stop_time must not fail by round-off.
  const double tolerance = 1e-9 * std::max(1.0, std::abs(time[last]));
  for (std::size_t k = rest; k < rows; ++k)
    if (time[k] - time[rest] >= r.stop_time - tolerance) {
      v.outcome = RockOutcome::Stopped;
      v.rest_time = time[rest];
      v.decided_time = time[k];
      return v;
    }
  v.rest_time = time[rest];  // undecided: at rest, but not for stop_time yet
  return v;
}

std::vector<RockVerdict> judge_rocks(const VerdictRules& rules,
                                     const std::vector<RockTrajectory>& rocks) {
  std::vector<RockVerdict> out;
  out.reserve(rocks.size());
  for (const RockTrajectory& t : rocks) {
    RockVerdict v = judge_rock(t.time, t.position, t.velocity, rules);
    v.body = t.body;
    v.name = t.name;
    out.push_back(std::move(v));
  }
  return out;
}

RockOutcome scenario_verdict(const std::vector<RockVerdict>& verdicts) {
  auto any = [&](RockOutcome o) {
    return std::any_of(verdicts.begin(), verdicts.end(),
                       [o](const RockVerdict& v) { return v.outcome == o; });
  };
  if (verdicts.empty()) return RockOutcome::Undecided;
  for (const RockOutcome o : {RockOutcome::Passed, RockOutcome::LeftDomain, RockOutcome::Undecided})
    if (any(o)) return o;
  return RockOutcome::Stopped;
}

}  // namespace stemdem
