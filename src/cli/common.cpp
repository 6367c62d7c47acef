// What the commands of the command line share (cli/common.hpp).
#include "cli/common.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/format.hpp"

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

namespace {

// The value as the user wrote it, quoted and shortened.
std::string shown(std::string_view text) { return fmt::format("'{}'", shortened(text)); }

// Whether the whole of text is a double (strtod's syntax: 2.5, 1e3, inf), read into value.
bool read_double(std::string_view text, double& value) {
  const std::string copy(text);
  char* end = nullptr;
  value = std::strtod(copy.c_str(), &end);
  return !copy.empty() && end == copy.c_str() + copy.size();
}

}  // namespace

std::string check_whole_number(std::string_view text, long long lo, long long hi) {
  const std::string expected = fmt::format("a whole number in [{}, {}]", lo, hi);
  std::string_view digits = text;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
  long long value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (!digits.empty() && end == digits.data() + digits.size()) {
    if (error == std::errc() && value >= lo && value <= hi) return "";
    return fmt::format("got {}, expected {}", shortened(text), expected);  // out of range
  }
  if (double real = 0.0; read_double(text, real))
    return fmt::format("got the real number {}, expected {}", shortened(text), expected);
  return fmt::format("got {}, expected {}", shown(text), expected);
}

std::string check_positive_number(std::string_view text, std::string_view unit) {
  const std::string expected =
      fmt::format("a number > 0{}", unit.empty() ? std::string() : fmt::format(" [{}]", unit));
  double value = 0.0;
  if (!read_double(text, value)) return fmt::format("got {}, expected {}", shown(text), expected);
  if (!std::isfinite(value))
    return fmt::format("got {}, expected a finite {}", shortened(text), expected.substr(2));
  if (!(value > 0.0)) return fmt::format("got {}, expected {}", shortened(text), expected);
  if (value < std::numeric_limits<double>::min())
    return fmt::format("got {}, expected {}: it is below {}, the smallest normal double", shortened(text),
                       expected, format_number(std::numeric_limits<double>::min()));
  return "";
}

}  // namespace stemdem
