#pragma once
// Where the time of a step goes: seconds and calls of each stage of step() (step.hpp), filled
// only when step() is given a StepProfile. `stemdem run --profile` and the benchmarks print it.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace stemdem {

// The stages in the order a step runs them: the one table of their names. Each name is the name
// of the function that is the stage (step.cpp, contact.hpp). kick and kick_bodies run twice.
#define STEMDEM_STEP_STAGES(X) \
  X(kick)                      \
  X(kick_bodies)               \
  X(constrain_for_drift)       \
  X(drift)                     \
  X(gravity)                   \
  X(bonds)                     \
  X(anchors)                   \
  X(cables)                    \
  X(broad_phase)               \
  X(narrow_phase)              \
  X(planes)                    \
  X(terrain)                   \
  X(release)                   \
  X(kinematic_body_work)       \
  X(point_loads)               \
  X(local_damping)             \
  X(reactions)                 \
  X(constrain_at_time)         \
  X(kinetic_energy)

enum class Stage : std::uint8_t {
#define STEMDEM_STAGE_ENUMERATOR(name) name,
  STEMDEM_STEP_STAGES(STEMDEM_STAGE_ENUMERATOR)
#undef STEMDEM_STAGE_ENUMERATOR
};

inline constexpr std::array kStageNames = {
#define STEMDEM_STAGE_NAME(name) std::string_view(#name),
    STEMDEM_STEP_STAGES(STEMDEM_STAGE_NAME)
#undef STEMDEM_STAGE_NAME
};
inline constexpr int kStageCount = static_cast<int>(kStageNames.size());

struct StageTime {
  double seconds = 0.0;  // [s] wall time, summed over the calls
  std::int64_t calls = 0;
};

struct StepProfile {
  std::array<StageTime, kStageCount> stages{};  // indexed by Stage
  StageTime step;  // whole steps (calls = steps): the reference of "% of step"

  StageTime& operator[](Stage s) { return stages[static_cast<std::size_t>(s)]; }
  const StageTime& operator[](Stage s) const { return stages[static_cast<std::size_t>(s)]; }
};

// A table, one line per stage that ran: stage, seconds, % of step, µs per call; then the time of
// the step outside the stages (the clock reads themselves, mostly) and the whole step.
std::string format_profile(const StepProfile& profile);

}  // namespace stemdem
