// A campaign checked and ready to run, and one sample's run (campaign/prepare.hpp).
#include "campaign/prepare.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/version.hpp"
#include "run/runner.hpp"
#include "scenario/compile.hpp"
#include "scenario/parse.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {
namespace {

std::string show_value(const CampaignValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  return format_number(std::get<double>(v));
}

// FNV-1a, 64 bits: a fingerprint that is the same on every machine and build.
std::uint64_t fnv1a(std::uint64_t h, std::string_view text) {
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The base scenario's spec of a document, without its settling: for what is fixed by the model
// (names, masses), at a fraction of the cost of the run.
CompiledScenario compile_unsettled(const toml::table& document, const std::string& file) {
  ScenarioSpec spec = parse_scenario_document(document, file);
  spec.simulation.settling_time.reset();
  return compile(spec);
}

// Puts value into the document at input k's key; a kinetic energy [J] becomes the length of its
// body's velocity, sqrt(2 E / m), with m the body's compiled mass (of the document so far, so that
// a varied density counts).
void put_value(toml::table& document, const PreparedCampaign& c, std::size_t k, const CampaignValue& value) {
  const KeyTarget& target = c.targets[k];
  if (target.kind != KeyKind::KineticEnergy) {
    set_key(document, c.spec.inputs[k].path, value);
    return;
  }
  const auto* energy = std::get_if<double>(&value);
  if (energy == nullptr) throw std::invalid_argument("a kinetic energy is a number [J]");
  if (!(*energy >= 0.0))
    throw std::invalid_argument(fmt::format("a kinetic energy is >= 0 [J], got {}", format_number(*energy)));
  const CompiledScenario compiled = compile_unsettled(document, c.spec.scenario);
  double mass = 0.0;
  for (const auto& b : compiled.model.bodies)
    if (b.name == target.body) mass = b.mass;
  if (!(mass > 0.0))
    throw std::invalid_argument(fmt::format("body '{}' has no mass: kinetic_energy needs a free body", target.body));
  set_key(document, target.velocity_path, std::sqrt(2.0 * *energy / mass));
}

// The values an input can take at its ends: those it is checked with before any run.
std::vector<CampaignValue> end_values(const CampaignInput& in) {
  if (in.levels > 0) return grid_levels(in);
  switch (in.distribution) {
    case Distribution::Choice:
      return in.choices;
    case Distribution::Uniform:
      return {in.min, in.max};
    case Distribution::Normal:
    case Distribution::Lognormal: {
      std::vector<CampaignValue> out;
      if (std::isfinite(in.min)) out.emplace_back(in.min);
      if (std::isfinite(in.max)) out.emplace_back(in.max);
      if (out.empty()) out.emplace_back(in.mean);
      return out;
    }
  }
  return {};
}

std::string this_worker() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  std::ostringstream thread;
  thread << std::this_thread::get_id();
  return fmt::format("{}/{}/{}", host, ::getpid(), thread.str());
}

}  // namespace

std::unique_ptr<PreparedCampaign> prepare_campaign(CampaignSpec spec, const std::string& campaign_text) {
  using namespace toml_reader;
  const std::string file = spec.scenario;
  const std::string text = read_text_file(file, "base scenario", "a TOML scenario file",
                                          spec.where, "campaign.scenario");
  const Context ctx{file};
  check_nesting(text, file, DocumentRules{.max_depth = 64, .depth_note = "a scenario needs at most 4",
                                          .what = "scenario"});
  toml::table document = parse_toml(text, ctx);

  // [set]: fixed values, in the base document itself, so that everything after sees them.
  for (const CampaignFixed& f : spec.fixed) {
    std::string why;
    const std::string key = "set." + toml_reader::key_text(f.path);
    const auto target = locate_key(document, f.path, &why);
    if (!target)
      throw InputError(f.where, key, fmt::format("expected a key of the base scenario {}: {}", file, why));
    if (target->kind == KeyKind::KineticEnergy)
      throw InputError(f.where, key, "kinetic_energy is derived from the velocity: give [set] the velocity");
    try {
      set_key(document, f.path, f.value);
      (void)parse_scenario_document(document, file);
    } catch (const std::invalid_argument& e) {
      throw InputError(f.where, key, e.what());
    } catch (const InputError& e) {
      throw InputError(f.where, key, fmt::format("the value {} does not fit the base scenario: {}",
                                                 show_value(f.value), e.what()));
    }
  }

  // The paths, before the sampler sees the inputs (it rounds those of integer keys).
  std::vector<KeyTarget> targets;
  for (std::size_t k = 0; k < spec.inputs.size(); ++k) {
    CampaignInput& in = spec.inputs[k];
    std::string why;
    const auto target = locate_key(document, in.path, &why);
    const std::string key = fmt::format("inputs[{}].path", k);
    if (!target)
      throw InputError(in.where, key, fmt::format("got \"{}\", expected a key of the base scenario {}: {}",
                                                  shortened(in.path), file, why));
    const bool words = in.distribution == Distribution::Choice &&
                       std::holds_alternative<std::string>(in.choices.front());
    if ((target->kind == KeyKind::Word) != words)
      throw InputError(in.where, key,
                       fmt::format("got \"{}\", {} in the base scenario, but the input draws {}", shortened(in.path),
                                   target->kind == KeyKind::Word ? "a word" : "a number",
                                   words ? "words" : "numbers"));
    for (const auto& choice : in.choices)
      if (std::holds_alternative<std::string>(choice) != words)
        throw InputError(in.where, fmt::format("inputs[{}].choices", k),
                         "got numbers and words mixed, expected choices of one kind");
    // Written as an integer: the key takes only integers when the parser refuses the same value
    // as a float (log_count = 3.0); else it was a number written without a point.
    if (target->integer) {
      toml::table probe = document;
      set_key(probe, in.path, *number_at(document, in.path), /*as_float=*/true);
      try {
        (void)parse_scenario_document(probe, file);
      } catch (const InputError& e) {
        in.integer = std::string_view(e.what()).find("expected an integer") != std::string_view::npos;
      }
    }
    targets.push_back(*target);
  }

  // The base scenario compiles; the outputs name what it has.
  const CompiledScenario base = compile_unsettled(document, file);

  std::string fingerprint_text = campaign_text;
  auto prepared = std::make_unique<PreparedCampaign>(std::move(spec));
  PreparedCampaign& c = *prepared;
  c.scenario_text = text;
  c.base_document = std::move(document);
  c.targets = std::move(targets);
  c.fingerprint = fnv1a(fnv1a(fnv1a(0xcbf29ce484222325ULL, fingerprint_text), text), kVersion);
  for (std::size_t i = 0; i < c.spec.outputs.size(); ++i) {
    const std::string& name = c.spec.outputs[i];
    try {
      c.outputs.push_back(output_reader(name, base));
    } catch (const std::invalid_argument& e) {
      throw InputError(c.spec.where, fmt::format("campaign.outputs[{}]", i), e.what());
    }
    c.output_words.push_back(output_is_word(name));
  }

  // Each input's ends, one at a time in the base scenario, make a scenario that parses.
  for (std::size_t k = 0; k < c.spec.inputs.size(); ++k) {
    const CampaignInput& in = c.spec.inputs[k];
    for (const CampaignValue& v : end_values(in)) {
      toml::table doc = c.base_document;
      try {
        put_value(doc, c, k, in.integer && std::holds_alternative<double>(v)
                                 ? CampaignValue(std::nearbyint(std::get<double>(v)))
                                 : v);
        (void)parse_scenario_document(doc, file);
      } catch (const InputError& e) {
        throw InputError(in.where, fmt::format("inputs[{}]", k),
                         fmt::format("its value {} at '{}' does not fit the base scenario: {}",
                                     show_value(v), shortened(in.path), e.what()));
      } catch (const std::invalid_argument& e) {
        throw InputError(in.where, fmt::format("inputs[{}]", k),
                         fmt::format("its value {} at '{}' does not fit: {}", show_value(v), shortened(in.path),
                                     e.what()));
      }
    }
  }
  return prepared;
}

toml::table sample_document(const PreparedCampaign& c, const std::vector<CampaignValue>& values) {
  toml::table doc = c.base_document;
  // Kinetic energies last: the mass they divide by is that of the sample (a varied density).
  for (std::size_t k = 0; k < values.size(); ++k)
    if (c.targets[k].kind != KeyKind::KineticEnergy) put_value(doc, c, k, values[k]);
  for (std::size_t k = 0; k < values.size(); ++k)
    if (c.targets[k].kind == KeyKind::KineticEnergy) put_value(doc, c, k, values[k]);
  return doc;
}

SampleRecord run_sample(const PreparedCampaign& c, std::int64_t index) {
  const auto start = std::chrono::steady_clock::now();
  SampleRecord r;
  r.index = index;
  r.seed = sample_seed(c.spec.seed, index);
  r.worker = this_worker();
  const auto fail = [&](SampleStatus status, const std::string& message) {
    r.status = status;
    r.error = message;
    r.outputs.clear();
    for (std::size_t i = 0; i < c.outputs.size(); ++i)
      r.outputs.push_back(c.output_words[i] ? CampaignValue(std::string())
                                            : CampaignValue(std::numeric_limits<double>::quiet_NaN()));
  };
  try {
    r.inputs = c.sampler.values(index);
    const toml::table doc = sample_document(c, r.inputs);
    const CompiledScenario compiled = compile(parse_scenario_document(doc, c.spec.scenario));
    RunOptions options;
    options.stop_requested = c.stop_requested;
    const RunResult result = run(compiled, options);
    if (result.interrupted) {
      fail(SampleStatus::Interrupted, "stopped by a signal before its end");
    } else {
      for (const OutputReader& read : c.outputs) r.outputs.push_back(read(compiled, result));
    }
  } catch (const InputError& e) {
    fail(SampleStatus::InputError, e.what());
  } catch (const std::invalid_argument& e) {
    fail(SampleStatus::InputError, e.what());
  } catch (const SimulationError& e) {
    fail(SampleStatus::SimulationError, e.what());
  } catch (const std::exception& e) {
    fail(SampleStatus::Error, e.what());
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace stemdem
