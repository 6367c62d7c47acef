// What the commands of the command line share (cli/common.hpp).
#include "cli/common.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>

#include <cmath>

namespace stemdem {

volatile std::sig_atomic_t g_stop_signal = 0;

namespace {
extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}
}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // a checkpoint being written goes on writing
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const auto s = static_cast<long long>(std::llround(seconds));
  if (s < 60) return fmt::format("{} s", s);
  if (s < 3600) return fmt::format("{} min {:02} s", s / 60, s % 60);
  return fmt::format("{} h {:02} min", s / 3600, (s % 3600) / 60);
}

StatusLine::StatusLine(double tty_interval, double plain_interval)
    : tty_(::isatty(::fileno(stderr)) != 0),
      tty_interval_(tty_interval),
      plain_interval_(plain_interval) {}

bool StatusLine::show(double wall_seconds, std::string_view text, bool final) {
  if (!final && wall_seconds - last_ < (tty_ ? tty_interval_ : plain_interval_)) return false;
  last_ = wall_seconds;
  if (tty_) {
    fmt::print(stderr, "\r{}   ", text);
    drawn_ = true;
  } else {
    fmt::print(stderr, "{}\n", text);
  }
  std::fflush(stderr);
  return true;
}

void StatusLine::end() {
  if (drawn_) fmt::print(stderr, "\n");
  drawn_ = false;
}

}  // namespace stemdem
