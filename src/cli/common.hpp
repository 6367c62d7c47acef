#pragma once
// What the commands of the command line share: exit codes, the stop signals, durations for people.
#include <csignal>
#include <string>
#include <string_view>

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

// The checks of numeric option values, in the user's words: "" when `text` is a whole number in
// [lo, hi] (check_whole_number) or a normal number > 0 (check_positive_number), else what was got
// and expected, for example "got 'abc', expected a whole number in [1, 3000]" or "got the real
// number 2.5, expected a whole number in [1, 64]".
// (CLI11's own range checks say "Value abc not in range 1 to 3000" of a word, and quote the
// largest double in full for a positive number.) The command line prefixes the option's name.
std::string check_whole_number(std::string_view text, long long lo, long long hi);
// unit: of the value, "s" ("" for none).
std::string check_positive_number(std::string_view text, std::string_view unit);

// A status line on stderr for long commands: redrawn in place on a terminal (at most every
// tty_interval [s]), a plain line every plain_interval [s] otherwise (logs, batch jobs). The
// caller says when: show() at any rate, with the wall time; a final show() is always printed.
class StatusLine {
 public:
  StatusLine(double tty_interval, double plain_interval);
  // Prints `text` if it is due (or `final`); returns whether it printed.
  bool show(double wall_seconds, std::string_view text, bool final = false);
  // Ends a line redrawn in place (nothing when none was drawn or not on a terminal).
  void end();
  bool on_terminal() const { return tty_; }

 private:
  bool tty_;
  double tty_interval_, plain_interval_;
  double last_ = -1e300;
  bool drawn_ = false;
};

}  // namespace stemdem
