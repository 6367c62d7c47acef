// The result files of a campaign (campaign/report.hpp).
#include "campaign/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "campaign/statistics.hpp"
#include "core/format.hpp"
#include "core/version.hpp"
#include "io/csv.hpp"

namespace stemdem {
namespace {

// A number as the other files write them; NaN (a failed sample, an event that did not happen)
// as an empty cell.
std::string csv_value(const CampaignValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return csv_field(*s);
  const double x = std::get<double>(v);
  return std::isnan(x) ? std::string() : format_number(x);
}

nlohmann::ordered_json json_number(double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); }

nlohmann::ordered_json json_value(const CampaignValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return json_number(std::get<double>(v));
}

nlohmann::ordered_json input_json(const CampaignInput& in) {
  nlohmann::ordered_json j;
  j["name"] = in.name;
  j["path"] = in.path;
  j["distribution"] = name_of(kDistributionNames, in.distribution);
  if (in.distribution == Distribution::Choice) {
    auto choices = nlohmann::ordered_json::array();
    for (const auto& c : in.choices) choices.push_back(json_value(c));
    j["choices"] = choices;
  } else {
    if (in.distribution != Distribution::Uniform) {
      j["mean"] = in.mean;
      j["sd"] = in.sd;
    }
    j["min"] = json_number(in.min);
    j["max"] = json_number(in.max);
  }
  if (in.levels > 0) j["levels"] = in.levels;
  if (in.integer) j["integer"] = true;
  return j;
}

bool numeric_input(const CampaignInput& in) {
  return !(in.distribution == Distribution::Choice && std::holds_alternative<std::string>(in.choices.front()));
}

nlohmann::ordered_json interval_json(long k, long n) {
  nlohmann::ordered_json j;
  j["k"] = k;
  if (n == 0) {
    j["p"] = nullptr;
    j["low"] = nullptr;
    j["high"] = nullptr;
    return j;
  }
  const ProportionInterval w = wilson_interval(k, n);
  j["p"] = w.proportion;
  j["low"] = w.low;
  j["high"] = w.high;
  return j;
}

// The classes of a word output: those of the verdict in their fixed order when it is one, else as
// they appear (sorted).
std::vector<std::string> classes_of(const std::vector<std::string>& values) {
  std::set<std::string> seen(values.begin(), values.end());
  std::vector<std::string> out;
  for (const char* known : {"stopped", "passed", "left_domain", "undecided", "broken", "intact"})
    if (seen.erase(known) != 0) out.emplace_back(known);
  out.insert(out.end(), seen.begin(), seen.end());
  return out;
}

// Equal bins over the range of the input: [min, max] when both are finite, else what was drawn.
std::vector<double> default_edges(const CampaignInput& in, const std::vector<double>& drawn) {
  constexpr int kBins = 5;
  double lo = in.min, hi = in.max;
  if (in.levels > 0 || in.distribution == Distribution::Choice || !std::isfinite(lo) || !std::isfinite(hi)) {
    lo = drawn.empty() ? 0.0 : *std::min_element(drawn.begin(), drawn.end());
    hi = drawn.empty() ? 1.0 : *std::max_element(drawn.begin(), drawn.end());
  }
  if (!(hi > lo)) hi = lo + 1.0;
  std::vector<double> edges;
  for (int b = 0; b <= kBins; ++b) edges.push_back(b == kBins ? hi : lo + (hi - lo) * b / kBins);
  return edges;
}

}  // namespace

CampaignCounts write_campaign_results(const std::string& folder, const PreparedCampaign& c,
                                      const std::map<std::int64_t, SampleRecord>& records,
                                      const ShardSelection& shard) {
  namespace fs = std::filesystem;
  const CampaignSpec& spec = c.spec;
  CampaignCounts counts;
  for (std::int64_t i = 0; i < spec.samples; ++i)
    if (shard.holds(i)) ++counts.samples;

  // results.csv and timings.csv, in index order.
  std::string results = "index,seed";
  for (const auto& in : spec.inputs) results += "," + csv_field(in.name);
  for (const auto& out : spec.outputs) results += "," + csv_field(out);
  results += ",status,error\n";
  std::string timings = "index,wall_seconds,worker\n";
  std::vector<const SampleRecord*> ok;
  nlohmann::ordered_json failures = nlohmann::ordered_json::array();
  for (const auto& [index, r] : records) {
    if (!shard.holds(index) || index >= spec.samples) continue;
    ++counts.recorded;
    results += fmt::format("{},{}", index, r.seed);
    for (const auto& v : r.inputs) results += "," + csv_value(v);
    for (const auto& v : r.outputs) results += "," + csv_value(v);
    results += fmt::format(",{},{}\n", status_name(r.status), csv_field(r.error));
    timings += fmt::format("{},{},{}\n", index, format_number(r.wall_seconds), csv_field(r.worker));
    if (r.status == SampleStatus::Ok) {
      ok.push_back(&r);
    } else {
      nlohmann::ordered_json f;
      f["index"] = index;
      f["status"] = status_name(r.status);
      f["error"] = r.error;
      failures.push_back(f);
    }
  }
  counts.ok = static_cast<std::int64_t>(ok.size());
  counts.failed = counts.recorded - counts.ok;

  // The statistics over the samples that ran to their end.
  const auto input_values = [&](std::size_t k) {
    std::vector<double> x;
    for (const SampleRecord* r : ok) x.push_back(std::get<double>(r->inputs[k]));
    return x;
  };
  nlohmann::ordered_json numeric, classes, sensitivity;
  nlohmann::ordered_json probabilities = nlohmann::ordered_json::array();
  for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
    const std::string& name = spec.outputs[o];
    if (!c.output_words[o]) {
      std::vector<double> y;
      for (const SampleRecord* r : ok) y.push_back(std::get<double>(r->outputs[o]));
      const NumericSummary s = summarise(y);
      nlohmann::ordered_json j;
      j["count"] = s.count;
      for (const auto& [key, value] : {std::pair{"mean", s.mean}, {"sd", s.sd}, {"min", s.min}, {"max", s.max},
                                       {"q05", s.q05}, {"q50", s.q50}, {"q95", s.q95}})
        j[key] = s.count > 0 ? json_number(value) : nlohmann::ordered_json();
      numeric[name] = j;
      nlohmann::ordered_json rho;
      for (std::size_t k = 0; k < spec.inputs.size(); ++k)
        if (numeric_input(spec.inputs[k])) {
          const auto r = spearman(input_values(k), y);
          rho[spec.inputs[k].name] = r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json();
        }
      sensitivity[name] = rho;
      continue;
    }
    std::vector<std::string> words;
    for (const SampleRecord* r : ok) words.push_back(std::get<std::string>(r->outputs[o]));
    const auto names = classes_of(words);
    nlohmann::ordered_json overall;
    overall["n"] = words.size();
    nlohmann::ordered_json per_class;
    for (const auto& cls : names)
      per_class[cls] = interval_json(static_cast<long>(std::count(words.begin(), words.end(), cls)),
                                     static_cast<long>(words.size()));
    overall["classes"] = per_class;
    classes[name] = overall;
    // Each class's indicator against each numeric input.
    nlohmann::ordered_json rho;
    for (const auto& cls : names) {
      std::vector<double> indicator;
      for (const auto& w : words) indicator.push_back(w == cls ? 1.0 : 0.0);
      nlohmann::ordered_json per_input;
      for (std::size_t k = 0; k < spec.inputs.size(); ++k)
        if (numeric_input(spec.inputs[k])) {
          const auto r = spearman(input_values(k), indicator);
          per_input[spec.inputs[k].name] = r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json();
        }
      rho[cls] = per_input;
    }
    sensitivity[name] = rho;
    // Per bin of each numeric input: its [[binning]] edges, else equal bins over its range.
    for (std::size_t k = 0; k < spec.inputs.size(); ++k) {
      const CampaignInput& in = spec.inputs[k];
      if (!numeric_input(in)) continue;
      const std::vector<double> x = input_values(k);
      std::vector<double> edges = default_edges(in, x);
      for (const auto& b : spec.binning)
        if (b.input == in.name) edges = b.edges;
      nlohmann::ordered_json table;
      table["output"] = name;
      table["input"] = in.name;
      table["edges"] = edges;
      nlohmann::ordered_json bins = nlohmann::ordered_json::array();
      for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
        const bool last = b + 2 == edges.size();
        std::vector<std::string> in_bin;
        for (std::size_t s = 0; s < x.size(); ++s)
          if (x[s] >= edges[b] && (x[s] < edges[b + 1] || (last && x[s] == edges[b + 1])))
            in_bin.push_back(words[s]);
        nlohmann::ordered_json bin;
        bin["low"] = edges[b];
        bin["high"] = edges[b + 1];
        bin["n"] = in_bin.size();
        nlohmann::ordered_json per;
        for (const auto& cls : names)
          per[cls] = interval_json(static_cast<long>(std::count(in_bin.begin(), in_bin.end(), cls)),
                                   static_cast<long>(in_bin.size()));
        bin["classes"] = per;
        bins.push_back(bin);
      }
      table["bins"] = bins;
      probabilities.push_back(table);
    }
  }

  nlohmann::ordered_json j;
  j["name"] = spec.name;
  j["stemdem_version"] = kVersion;
  j["campaign_file"] = spec.file;
  j["scenario"] = spec.scenario;
  j["fingerprint"] = fmt::format("{:016x}", c.fingerprint);
  j["method"] = name_of(kMethodNames, spec.method);
  j["seed"] = spec.seed;
  j["samples"] = spec.samples;
  if (shard.active()) j["shard"] = fmt::format("{}/{}", shard.index, shard.count);
  nlohmann::ordered_json fixed = nlohmann::ordered_json::object();
  for (const auto& f : spec.fixed) fixed[f.path] = json_value(f.value);
  j["set"] = fixed;
  auto inputs = nlohmann::ordered_json::array();
  for (const auto& in : spec.inputs) inputs.push_back(input_json(in));
  j["inputs"] = inputs;
  j["outputs"] = spec.outputs;
  j["counts"] = {{"samples", counts.samples}, {"recorded", counts.recorded}, {"ok", counts.ok},
                 {"failed", counts.failed}};
  j["failures"] = failures;
  j["classes"] = classes.is_null() ? nlohmann::ordered_json::object() : classes;
  j["probabilities"] = probabilities;
  j["numeric"] = numeric.is_null() ? nlohmann::ordered_json::object() : numeric;
  j["sensitivity"] = sensitivity.is_null() ? nlohmann::ordered_json::object() : sensitivity;

  const fs::path dir(folder);
  write_file_atomically((dir / "results.csv").string(), results);
  write_file_atomically((dir / "timings.csv").string(), timings);
  write_file_atomically((dir / "campaign.json").string(), j.dump(2) + "\n");
  return counts;
}

}  // namespace stemdem
