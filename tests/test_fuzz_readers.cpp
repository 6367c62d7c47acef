// Mutation fuzzing of every reader of user files (docs/reliability.md, issue 15 §6): the example
// scenarios (scenario/parse + compile, and a few steps of the small ones), the experiment files and
// their CSV curves (calibration/experiment + the calibration's scenario, compiled), the campaign
// files (campaign/parse + prepare) and the ESRI terrain grid (scenario/esri_grid). Each mutated
// file must be read, or refused with stemdem::InputError (a run of a few steps may also end with
// SimulationError); any other exception fails the test, a crash or a sanitizer report ends it, and
// a watchdog aborts on an input that takes more than kHangSeconds (printing it).
//
// Mutations, 1 to 3 per input, from a fixed seed (STEMDEM_TEST_SEED replays another): a byte
// changed, a TOML or CSV token inserted, bytes deleted, a line duplicated or deleted, a number
// replaced by an extreme one (1e308, -0, nan, 1e-320, 2^63, 20.0 for an integer, ...), the file
// truncated, a long run of one character inserted (a huge key, number or cell: the messages must
// stay short). STEMDEM_FUZZ_ITERATIONS=N runs N inputs per reader instead of the default (a longer
// run: docs/reliability.md). The checkpoint reader has its own fuzzer (EditedCheckpoint.* in
// tests/test_checkpoint.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <random>
#include <string>
#include <string_view>
#include <thread>
#include <typeinfo>
#include <vector>

#include "calibration/experiment.hpp"
#include "calibration/parameters.hpp"
#include "calibration/simulate.hpp"
#include "campaign/parse.hpp"
#include "campaign/prepare.hpp"
#include "core/error.hpp"
#include "physics/clump.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/esri_grid.hpp"
#include "scenario/parse.hpp"
#include "test_support.hpp"

namespace stemdem {
namespace {

using test::example_path;
using test::read_text;
using test::test_seed;

// A single input that takes longer than this is a hang (the sanitizer build is ~10x slower than
// the release one, where no input takes more than a few ms).
constexpr double kHangSeconds = 30.0;
// The longest message a refused input may get: a location, a key, a value and what was expected,
// with a list of up to 12 names; not the whole of a damaged line.
constexpr std::size_t kMaxMessageBytes = 1000;

// The sanitizer build runs some 5-10 times slower (13 s for the defaults): half of them there
// keep it under 10 s.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kSanitizerDivisor = 2;
#else
constexpr int kSanitizerDivisor = 1;
#endif

// Inputs per reader: the default (halved in the sanitizer build), or STEMDEM_FUZZ_ITERATIONS.
int iterations(int default_count) {
  if (const char* env = std::getenv("STEMDEM_FUZZ_ITERATIONS")) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (end == env || *end != '\0' || n < 1)
      throw std::invalid_argument(std::string("STEMDEM_FUZZ_ITERATIONS='") + env +
                                  "': expected a whole number >= 1");
    return static_cast<int>(std::min<long>(n, 100000000));
  }
  return default_count / kSanitizerDivisor;
}

// --- Mutations ---------------------------------------------------------------------------------

// Numbers at the edges of what a double or an integer holds, and those that readers confuse.
const std::vector<std::string_view> kExtremeNumbers = {
    "1e308",  "-1e308", "1e309",  "-0",      "-0.0",  "0",       "0.0",    "nan",
    "-nan",   "inf",    "-inf",   "+inf",    "1e-320", "4.9e-324", "-1e-320", "2.2e-308",
    "9223372036854775807", "-9223372036854775808", "9223372036854775808",
    "99999999999999999999999", "2147483647", "2147483648", "-2147483649", "4294967296",
    "20.0",   "1.5",    "-1",     "1",       "2",     "1e7",     "1e16",   "1e-300",
    "0x10",   "1_000",  "1e",     ".5",      "5.",    "+",       "-",      "1e99999"};

// Tokens of TOML and CSV syntax that change a document's structure.
const std::vector<std::string_view> kTokens = {
    "[",  "]",   "[[",  "]]", "{",  "}",    ",",  "=",  "\"", "'",  "\"\"\"", "'''",
    "#",  "\n",  "\r\n", ".",  "\\", "\\u",  "\t", " ",  "[a]", "a = 1", "x.y.z = 2",
    "\xEF\xBB\xBF", "\xC3", "\xFF", std::string_view("\0", 1), ";", "e", "[kN]", "[mm]"};

// The spans of the text that look like numbers (a digit, with signs, dots, exponents).
std::vector<std::pair<std::size_t, std::size_t>> number_spans(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  auto part = [](char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-' ||
           c == '_';
  };
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] >= '0' && text[i] <= '9' && (i == 0 || !std::isalpha(static_cast<unsigned char>(text[i - 1])))) {
      std::size_t begin = i;
      if (begin > 0 && (text[begin - 1] == '-' || text[begin - 1] == '+')) --begin;
      std::size_t end = i;
      while (end < text.size() && part(text[end])) ++end;
      spans.emplace_back(begin, end - begin);
      i = end;
    } else {
      ++i;
    }
  }
  return spans;
}

// The starts of the text's lines.
std::vector<std::size_t> line_starts(const std::string& text) {
  std::vector<std::size_t> starts{0};
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' && i + 1 < text.size()) starts.push_back(i + 1);
  return starts;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(std::string text) {
    const int changes = 1 + static_cast<int>(below(3));
    for (int k = 0; k < changes; ++k) mutate_once(text);
    return text;
  }

 private:
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }

  void mutate_once(std::string& text) {
    if (text.empty()) {
      text = std::string(kTokens[below(kTokens.size())]);
      return;
    }
    switch (below(11)) {
      case 0: {  // a byte changed, or one of its bits
        const std::size_t at = below(text.size());
        text[at] = below(2) == 0 ? static_cast<char>(rng_())
                                 : static_cast<char>(text[at] ^ (1 << below(8)));
        break;
      }
      case 1:  // a token inserted
        text.insert(below(text.size() + 1), kTokens[below(kTokens.size())]);
        break;
      case 2: {  // bytes deleted
        const std::size_t at = below(text.size());
        text.erase(at, 1 + below(16));
        break;
      }
      case 3: {  // a line duplicated
        const auto starts = line_starts(text);
        const std::size_t k = below(starts.size());
        const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : text.size();
        std::string line = text.substr(starts[k], end - starts[k]);
        if (line.empty() || line.back() != '\n') line += '\n';
        text.insert(starts[below(starts.size())], line);
        break;
      }
      case 4: {  // a line deleted
        const auto starts = line_starts(text);
        const std::size_t k = below(starts.size());
        const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : text.size();
        text.erase(starts[k], end - starts[k]);
        break;
      }
      case 5:
      case 6:
      case 7: {  // a number replaced by an extreme one (the most common: values are the input)
        const auto spans = number_spans(text);
        if (spans.empty()) break;
        const auto [at, size] = spans[below(spans.size())];
        text.replace(at, size, kExtremeNumbers[below(kExtremeNumbers.size())]);
        break;
      }
      case 8:  // truncated
        text.resize(below(text.size()));
        break;
      case 9: {  // a long run of one character (a huge key, number, cell or word)
        constexpr std::string_view kRunOf = "a9_.x\" ,[";
        text.insert(below(text.size() + 1), std::string(100 + below(3000), kRunOf[below(kRunOf.size())]));
        break;
      }
      default: {  // a random run of bytes inserted
        std::string junk(1 + below(8), '\0');
        for (char& c : junk) c = static_cast<char>(rng_());
        text.insert(below(text.size() + 1), junk);
        break;
      }
    }
  }

  std::mt19937_64 rng_;
};

// --- The harness -------------------------------------------------------------------------------

// Aborts the process, printing the input, when one input runs longer than kHangSeconds.
class Watchdog {
 public:
  Watchdog() : thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void start(const std::string* input) {
    std::lock_guard lock(mutex_);
    input_ = input;
    started_ = std::chrono::steady_clock::now();
  }

 private:
  void watch() {
    std::unique_lock lock(mutex_);
    while (!done_) {
      wake_.wait_for(lock, std::chrono::milliseconds(200));
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
      if (!done_ && input_ != nullptr && seconds > kHangSeconds) {
        std::cerr << "fuzz: one input has run for " << seconds << " s (a hang); the input:\n"
                  << *input_ << "\n";
        std::abort();
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  const std::string* input_ = nullptr;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::thread thread_;
};

struct Tally {
  int accepted = 0;  // read (and compiled, run) without an error
  int refused = 0;   // InputError
  int failed = 0;    // SimulationError of the few steps run
};

// Feeds `count` mutations of each of `originals` to `read`; returns how they ended. An exception
// other than InputError and SimulationError fails the test with the input shown.
Tally fuzz(const std::vector<std::string>& originals, int count, std::uint64_t seed,
           const std::function<void(const std::string& text, std::size_t original)>& read) {
  Mutator mutator(seed);
  Watchdog watchdog;
  Tally tally;
  int unexpected = 0, long_messages = 0;
  const auto started = std::chrono::steady_clock::now();
  for (int trial = 0; trial < count; ++trial) {
    const std::size_t original = static_cast<std::size_t>(trial) % originals.size();
    const std::string input = mutator.mutate(originals[original]);
    watchdog.start(&input);
    try {
      read(input, original);
      ++tally.accepted;
    } catch (const InputError& e) {
      ++tally.refused;
      // A message says where and what: never empty, never a wall of text (the user's text in it
      // is quoted with about 100 bytes at most: core/format.hpp, shortened).
      const std::string_view message = e.what();
      EXPECT_FALSE(message.empty());
      if (message.size() > kMaxMessageBytes && ++long_messages <= 3)
        ADD_FAILURE() << "trial " << trial << ": a message of " << message.size()
                      << " bytes:\n" << message.substr(0, 2000) << "\ninput:\n" << input;
    } catch (const SimulationError&) {
      ++tally.failed;
    } catch (const std::exception& e) {
      if (++unexpected <= 5)
        ADD_FAILURE() << "trial " << trial << ": " << typeid(e).name() << ": " << e.what()
                      << "\ninput (mutation of original " << original << "):\n" << input;
    }
    watchdog.start(nullptr);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(unexpected, 0);
  std::cout << "[ fuzz     ] " << count << " inputs in " << seconds << " s: " << tally.accepted
            << " read, " << tally.refused << " refused (InputError), " << tally.failed
            << " failed while running (SimulationError)\n";
  return tally;
}

std::vector<std::string> texts(const std::vector<std::string>& files) {
  std::vector<std::string> out;
  for (const auto& f : files) {
    out.push_back(read_text(example_path(f)));
    if (out.back().empty()) throw std::runtime_error("cannot read example " + f);
  }
  return out;
}

// At most this many nodes are compiled (a mutated `segments = 10000000` would take seconds and
// gigabytes to build: that is the memory check's business, not the readers').
constexpr double kMaxNodesCompiled = 5000.0;
// Clump spheres count as this many nodes each (a clump of 500 spheres compiles in about 2 s).
constexpr double kNodesPerClumpSphere = 25.0;
// At most this many are run for a few steps.
constexpr double kMaxNodesRun = 400.0;

// A rough bound on the nodes the spec makes (stems' and structures' segments); infinite when it
// cannot be told (compile then refuses the spec anyway, or it is skipped).
double nodes_of(const ScenarioSpec& spec) {
  double nodes = 0.0;
  for (const StemSpec& s : spec.stems) {
    if (s.segments) {
      nodes += *s.segments + 1.0;
    } else if (s.segment_length) {
      const double length = s.end ? (*s.end - s.start).norm() : s.length.value_or(0.0);
      nodes += length / *s.segment_length + 2.0;
    }
  }
  for (const StructureSpec& st : spec.structures) {
    const double logs = st.log_count.value_or(1);
    const double stumps = st.stumps_per_log.value_or(2) + static_cast<double>(st.stump_offsets.size());
    const double per_log = st.log_length / st.segment_length + 2.0 +
                           stumps * (st.stump_height.value_or(1.0) / st.segment_length + 2.0);
    nodes += logs * per_log;
  }
  // A preset clump's spheres cost its mass integration (seconds for a thousand): as nodes.
  for (const BodySpec& b : spec.bodies) {
    nodes += kNodesPerClumpSphere * static_cast<double>(b.spheres.size());
    if (b.preset && b.semi_axes && b.semi_axes->minCoeff() > 0.0)
      nodes += kNodesPerClumpSphere * clump_preset_sphere_count(*b.preset, *b.semi_axes, kMaxNodesCompiled);
  }
  return std::isfinite(nodes) ? nodes : std::numeric_limits<double>::infinity();
}

// Compiles the spec when it is small enough (without its settling, a dynamic run of its own),
// and runs a few steps when it is small and dynamic.
void compile_and_step(ScenarioSpec spec) {
  const double nodes = nodes_of(spec);
  if (!(nodes <= kMaxNodesCompiled)) return;
  spec.simulation.settling_time.reset();
  const CompiledScenario sc = compile(spec);
  if (nodes <= kMaxNodesRun && sc.solver == SolverKind::Dynamic) {
    Runner runner(sc, initial_snapshot(sc), RunOptions{});
    runner.advance(std::min<std::int64_t>(runner.end_step(), 3));
  }
}

// --- The readers -------------------------------------------------------------------------------

const std::vector<std::string> kScenarioExamples = {
    "cantilever_tip_load.toml",      "drop_weight_break.toml",
    "drop_weight_impact.toml",       "free_vibration.toml",
    "press_three_point.toml",        "simply_supported_central_load.toml",
    "single_bond_cyclic.toml",       "three_point_bending.toml",
    "rockfall/clump_on_terrain.toml", "rockfall/felled_logs_break.toml",
    "rockfall/felled_logs_settling.toml", "rockfall/felled_logs_stop.toml",
    "rockfall/sphere_into_log.toml", "rockfall/stump_pushed.toml"};

TEST(FuzzReaders, MutatedScenariosAreReadOrRefusedWithAnInputError) {
  const std::vector<std::string> originals = texts(kScenarioExamples);
  const Tally t = fuzz(originals, iterations(1000), test_seed(1501),
                       [&](const std::string& text, std::size_t k) {
                         // The example's own path: its terrain grid is found next to it.
                         compile_and_step(parse_scenario(text, example_path(kScenarioExamples[k]).string()));
                       });
  EXPECT_GT(t.refused, 0);
  EXPECT_GT(t.accepted, 0) << "mutations that keep a file valid must be read";
}

const std::vector<std::string> kExperimentExamples = {"calibration/spruce_three_point.toml",
                                                      "calibration/spruce_drop_weight.toml"};

// The experiment file, its curve read from the CSV it names, the calibration's starting point
// and the scenario of its first simulation, compiled.
void read_and_compile_experiment(const ExperimentSpec& e) {
  const ParamValues start = start_parameters({e});
  const PreparedExperiment prepared = prepare_experiment(e, start);
  ScenarioSpec spec = experiment_scenario(prepared, start);
  if (nodes_of(spec) <= kMaxNodesCompiled) (void)compile(spec);
}

TEST(FuzzReaders, MutatedExperimentFilesAreReadOrRefusedWithAnInputError) {
  const std::vector<std::string> originals = texts(kExperimentExamples);
  const Tally t = fuzz(originals, iterations(200), test_seed(1502),
                       [&](const std::string& text, std::size_t k) {
                         read_and_compile_experiment(
                             parse_experiment(text, example_path(kExperimentExamples[k]).string()));
                       });
  EXPECT_GT(t.refused, 0);
  EXPECT_GT(t.accepted, 0);
}

TEST(FuzzReaders, MutatedCurveCsvFilesAreReadOrRefusedWithAnInputError) {
  const std::vector<std::string> originals =
      texts({"calibration/spruce_three_point.csv", "calibration/spruce_drop_weight.csv"});
  const std::vector<ExperimentKind> kinds = {ExperimentKind::QuasiStatic, ExperimentKind::Impact};
  // The curves' experiments, to take each read curve through the calibration's set-up.
  std::vector<ExperimentSpec> experiments;
  for (const auto& f : kExperimentExamples) experiments.push_back(parse_experiment_file(example_path(f).string()));
  const Tally t = fuzz(originals, iterations(300), test_seed(1503),
                       [&](const std::string& text, std::size_t k) {
                         ExperimentSpec e = experiments[k];
                         e.curve = parse_curve_csv(text, "curve.csv", kinds[k]);
                         if (e.failure_time && *e.failure_time > e.curve.time.back())
                           return;  // parse_experiment refuses it (at failure_time)
                         // The curve as the calibration uses it: its starting point, the
                         // loading path of a quasi-static test.
                         (void)prepare_experiment(e, start_parameters({e}));
                       });
  EXPECT_GT(t.refused, 0);
  EXPECT_GT(t.accepted, 0);
}

TEST(FuzzReaders, MutatedCampaignFilesAreReadOrRefusedWithAnInputError) {
  const std::vector<std::string> files = {"campaigns/drop_weight_breaking.toml",
                                          "campaigns/felled_logs_energy.toml"};
  const std::vector<std::string> originals = texts(files);
  const Tally t = fuzz(originals, iterations(100), test_seed(1504),
                       [&](const std::string& text, std::size_t k) {
                         CampaignSpec spec = parse_campaign(text, example_path(files[k]).string());
                         (void)prepare_campaign(std::move(spec), text);
                       });
  EXPECT_GT(t.refused, 0);
  EXPECT_GT(t.accepted, 0);
}

TEST(FuzzReaders, MutatedTerrainGridsAreReadOrRefusedWithAnInputError) {
  const std::vector<std::string> originals = texts({"rockfall/terrain.asc"});
  const Tally t = fuzz(originals, iterations(1000), test_seed(1505),
                       [&](const std::string& text, std::size_t) {
                         (void)parse_esri_grid(text, "terrain.asc");
                       });
  EXPECT_GT(t.refused, 0);
  EXPECT_GT(t.accepted, 0);
}

}  // namespace
}  // namespace stemdem
