#include "physics/step_profile.hpp"

#include <fmt/format.h>

namespace stemdem {

std::string format_profile(const StepProfile& p) {
  const double total = p.step.seconds;
  auto line = [total](std::string_view name, const StageTime& t) {
    const double share = total > 0.0 ? 100.0 * t.seconds / total : 0.0;
    const double per_call = t.calls > 0 ? 1e6 * t.seconds / static_cast<double>(t.calls) : 0.0;
    return fmt::format("{:<22}{:>12.6f}{:>12.1f}{:>14.3f}\n", name, t.seconds, share, per_call);
  };
  std::string out = fmt::format("{:<22}{:>12}{:>12}{:>14}\n", "stage", "seconds", "% of step",
                                "µs per call");
  double in_stages = 0.0;
  for (int k = 0; k < kStageCount; ++k) {
    const StageTime& t = p.stages[static_cast<std::size_t>(k)];
    in_stages += t.seconds;
    if (t.calls > 0) out += line(kStageNames[static_cast<std::size_t>(k)], t);
  }
  out += line("(between stages)", StageTime{total - in_stages, p.step.calls});
  out += line("step", p.step);
  return out;
}

}  // namespace stemdem
