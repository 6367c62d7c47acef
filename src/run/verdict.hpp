#pragma once
// The verdict of each rock (docs/model.md section 12): a pure function of its trajectory (the
// history rows: time, centre, velocity), the structure's downhill line and the thresholds
// (scenario/verdict_line.hpp). With s(t) = (x_h(t) - p0) . d the centre's distance past the line
// (d: downhill, unit and horizontal) and the rows read in time order:
//   passed       the first row with s > 0; the crossing time is interpolated linearly between
//                that row and the one before: t = t0 + (t1 - t0) (0 - s0) / (s1 - s0).
//   left_domain  the first row with the centre outside the domain (x_min <= x <= x_max,
//                y_min <= y <= y_max), before any crossing; the exit time is where the straight
//                path between the two rows meets the first bound it breaks. Both in one interval:
//                the earlier wins; a tie is passed.
//   stopped      neither, and |v| < stop_speed at every row from some row t_r to the last one,
//                with t_last - t_r >= stop_time (to round-off): at rest for the settle time when
//                the run ends. Decided at the first of those rows with t - t_r >= stop_time.
//   undecided    none of these: still moving (or not at rest for stop_time yet: then t_r is
//                its rest_time) upslope of the line at the end; the run is too short to tell.
// A rest that ends (the rock moves again) does not decide: only the rest that lasts to the end.
#include <vector>

#include "run/results.hpp"
#include "scenario/verdict_line.hpp"

namespace stemdem {

// One rock's verdict from its rows (time in increasing order; the three arrays of one size). No
// row: undecided, with zero final values.
RockVerdict judge_rock(const std::vector<double>& time, const std::vector<Vec3>& position,
                       const std::vector<Vec3>& velocity, const VerdictRules& rules);

// Every rock's, in the trajectories' order (with its body and name).
std::vector<RockVerdict> judge_rocks(const VerdictRules& rules,
                                     const std::vector<RockTrajectory>& rocks);

// The scenario's verdict: "passed" if any rock passed, else "left_domain" if any left, else
// "undecided" if any is undecided, else "stopped". No rock: undecided.
RockOutcome scenario_verdict(const std::vector<RockVerdict>& verdicts);

}  // namespace stemdem
