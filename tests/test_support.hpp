#pragma once
// Helpers shared by the tests: the seed of their random numbers, edited test documents and the
// errors they must raise, a temporary folder, whole files as text, the examples of the source
// tree, and `stemdem` as a child process. Header-only because
// every test is one executable of one .cpp file (tests/CMakeLists.txt); STEMDEM_SOURCE_DIR and
// STEMDEM_BINARY are defined for each of them there.
#include <errno.h>  // errno and glibc's program_invocation_short_name
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace stemdem::test {

// --- Random numbers ----------------------------------------------------------------------------

// The seed of a test's random numbers: `fixed` (each call site has its own), unless the
// environment sets STEMDEM_TEST_SEED to a whole number, which then seeds every generator. The
// seed in use is printed on stdout and recorded as the test's property `seed` (in the XML report
// of --gtest_output=xml), so that a failure can be replayed with STEMDEM_TEST_SEED=<seed>.
inline std::uint64_t test_seed(std::uint64_t fixed) {
  std::uint64_t seed = fixed;
  if (const char* env = std::getenv("STEMDEM_TEST_SEED")) {
    const std::string_view text(env);
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seed);
    if (error != std::errc() || end != text.data() + text.size())
      throw std::invalid_argument("STEMDEM_TEST_SEED='" + std::string(text) +
                                  "': expected a whole number >= 0");
  }
  std::cout << "[ seed     ] " << seed << " (STEMDEM_TEST_SEED=" << seed << " to replay)\n";
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

// --- Test documents and their errors --------------------------------------------------------

// `text` with the first `from` replaced by `to`. A `from` that is not in the text is a bug of the
// test: std::logic_error.
inline std::string replaced(std::string_view text, std::string_view from, std::string_view to) {
  std::string out(text);
  const std::size_t at = out.find(from);
  if (at == std::string::npos)
    throw std::logic_error("test bug: not in the document: " + std::string(from));
  return out.replace(at, from.size(), to);
}

// 1-based line of the first `marker` in `text` (std::logic_error if it is not there).
inline int line_of(std::string_view text, std::string_view marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string_view::npos)
    throw std::logic_error("test bug: marker not found: " + std::string(marker));
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// The InputError that `f` throws; a test failure (showing `input`) and an empty error if none.
inline InputError error_of(const std::function<void()>& f, std::string_view input = {}) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError" << (input.empty() ? "" : " for:\n") << input;
  return InputError({}, "", "");
}

// A bad input document and what its InputError must say: substrings of the message (key, value,
// what was expected) and the line it points at (the offending value, or for a missing key the
// table that should hold it). The parametrised tests of bad input are made of these.
struct BadInput {
  std::string name;
  std::string toml;
  std::vector<std::string> expected;
  int line;
};
inline void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

// The case whose error points at the line of `marker` in the document.
inline BadInput bad(std::string name, std::string toml, std::vector<std::string> expected,
                    std::string_view marker) {
  const int line = line_of(toml, marker);
  return {std::move(name), std::move(toml), std::move(expected), line};
}

// --- Files -----------------------------------------------------------------------------------

// The bytes of a file ("" if it cannot be read: the expectations on its content then fail).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The lines of a text, without their '\n'.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The comma-separated cells of a CSV line; a trailing comma is a last, empty cell (so that a row
// missing its last value has as many cells as the header).
inline std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// A fresh folder under the system's temporary folder (mkdtemp: unique, so that tests run in
// parallel by ctest never share one), removed with its content when the object goes. A member
// of a gtest fixture gives every test of the fixture its own folder. Its name starts with
// stemdem_ and the test program's name (glibc's program_invocation_short_name), so that a
// folder left by a crashed test says where it comes from.
class TempDir {
 public:
  TempDir() : TempDir(std::string("stemdem_") + program_invocation_short_name) {}
  explicit TempDir(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;  // a destructor must not throw; a left-over folder is harmless
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // The path of `name` in the folder.
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes `text` into `name` (its folders made first); returns its path.
  std::string write(const std::string& name, std::string_view text) const {
    const std::filesystem::path file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }

 private:
  std::filesystem::path path_;
};

// --- The source tree -------------------------------------------------------------------------

// The tests read the examples where they are in the source tree, not a copy, so that what the
// tests check is what users get.
inline std::filesystem::path examples_dir() {
  return std::filesystem::path(STEMDEM_SOURCE_DIR) / "examples";
}
inline std::filesystem::path example_path(const std::string& name) { return examples_dir() / name; }

// --- The stemdem binary ----------------------------------------------------------------------

// How a child stemdem ended and what it printed.
struct Outcome {
  int status = -1;  // as from waitpid; -1 (not exited) until it has been waited for
  std::string out;  // stdout
  std::string err;  // stderr
  bool exited() const { return WIFEXITED(status); }
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

// A started stemdem, not yet waited for.
struct Child {
  pid_t pid = -1;
  std::filesystem::path out, err;  // the files of its stdout and stderr
};

// Starts `stemdem ARGS` with `dir` as its working folder and its stdout and stderr in files of
// their own there; `env` entries ("NAME=value") are added to (or replace those of) the test's
// environment. fork/exec rather than a shell: the arguments need no quoting, and the caller has
// the pid to signal (the checkpoint tests kill runs) and may start several at once.
// spawn_program: the same for any program (an absolute path), such as mpirun.
inline Child spawn_program(const std::filesystem::path& dir, const std::string& program,
                           const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  static int calls = 0;  // capture files are numbered so that no two children share one
  const std::string n = std::to_string(calls++);
  Child c;
  c.out = dir / ("stdout" + n + ".txt");
  c.err = dir / ("stderr" + n + ".txt");
  // Everything the child needs is made before fork: it may only make async-signal-safe calls.
  std::vector<std::string> all = {program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> added = env;
  for (const std::string& a : added)
    if (a.find('=') == std::string::npos) throw std::invalid_argument("not NAME=value: " + a);
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    bool replaced = false;
    for (const std::string& a : added)  // the same "NAME=" at the start
      replaced = replaced || std::strncmp(*e, a.c_str(), a.find('=') + 1) == 0;
    if (!replaced) envp.push_back(*e);
  }
  for (std::string& a : added) envp.push_back(a.data());
  envp.push_back(nullptr);
  const std::string cwd = dir.string(), out = c.out.string(), err = c.err.string();
  c.pid = ::fork();
  if (c.pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (c.pid == 0) {  // the files are opened before chdir, so that a relative `dir` works too
    const int fd_out = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fd_err = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd_out < 0 || fd_err < 0 || ::dup2(fd_out, 1) < 0 || ::dup2(fd_err, 2) < 0) ::_exit(126);
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  return c;
}

inline Child spawn_stemdem(const std::filesystem::path& dir, const std::vector<std::string>& args,
                           const std::vector<std::string>& env = {}) {
  return spawn_program(dir, STEMDEM_BINARY, args, env);
}

// Waits for a child to end and reads what it printed.
inline Outcome finish(const Child& c) {
  Outcome o;
  while (::waitpid(c.pid, &o.status, 0) < 0 && errno == EINTR) {
  }
  o.out = read_text(c.out);
  o.err = read_text(c.err);
  return o;
}

// Runs `stemdem ARGS` in `dir` to its end (see spawn_stemdem).
inline Outcome run_stemdem(const std::filesystem::path& dir, const std::vector<std::string>& args,
                           const std::vector<std::string>& env = {}) {
  return finish(spawn_stemdem(dir, args, env));
}

}  // namespace stemdem::test
