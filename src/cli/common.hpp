#pragma once
// What the commands of the command line share: exit codes, the stop signals, durations for people.
#include <csignal>
#include <string>

namespace stemdem {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

// SIGINT / SIGTERM: the number of the first one; runs and campaigns poll it, keep what is done and
// stop. A second signal ends the process at once (the default action).
extern volatile std::sig_atomic_t g_stop_signal;
void install_stop_handlers();

// A wall-clock duration for people: "42 s", "12 min 05 s", "3 h 04 min".
std::string format_duration(double seconds);

}  // namespace stemdem
