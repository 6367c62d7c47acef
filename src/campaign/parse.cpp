// Campaign file -> CampaignSpec (docs/campaigns.md, "The campaign file").
#include "campaign/parse.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/names.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {
namespace {

using namespace toml_reader;


// A choice: a number or a word, as written.
CampaignValue read_choice_value(const Field& f) {
  if (f.node->is_string()) return read_string(f);
  if (f.node->is_integer() || f.node->is_floating_point()) return read_number(f);
  f.fail(fmt::format("{}, expected a number or a string", describe(*f.node)));
}

CampaignInput read_input(const Table& t, SamplingMethod method) {
  t.allow_only({"name", "path", "distribution", "min", "max", "mean", "sd", "choices", "levels"});
  CampaignInput in;
  in.where = t.where();
  const Field path = t.require("path", {}, "a dotted key path into the base scenario");
  in.path = read_string(path, "a dotted key path into the base scenario, e.g. \"bodies.rock.velocity\"");
  if (in.path.empty() || in.path.front() == '.' || in.path.back() == '.' ||
      in.path.find("..") != std::string::npos)
    path.fail(fmt::format("got {}, expected a dotted key path such as \"bodies.rock.velocity\"",
                          quote(in.path)));
  in.name = t.get("name") ? read_name(*t.get("name"), "input name") : in.path;
  const Field dist = t.require("distribution", {}, "one of " + join_names(names_of(kDistributionNames), false));
  in.distribution = read_named(dist, kDistributionNames);

  const auto forbid = [&](std::initializer_list<std::string_view> keys, std::string_view why) {
    std::vector<ForbiddenKey> forbidden;
    for (const auto k : keys) forbidden.push_back({k, std::string(why)});
    reject_forbidden(t, forbidden);
  };
  const auto bounds = [&](bool required) {
    if (required) {
      in.min = read_number(t.require("min", {}, "a number"));
      in.max = read_number(t.require("max", {}, "a number"));
    } else {
      if (auto f = t.get("min")) in.min = read_number(*f);
      if (auto f = t.get("max")) in.max = read_number(*f);
    }
    if (!(in.min < in.max)) {
      const Field f = *t.get("max");
      f.fail(fmt::format("got {}, expected a number > min = {}", format_number(in.max),
                         format_number(in.min)));
    }
  };
  switch (in.distribution) {
    case Distribution::Uniform:
      forbid({"mean", "sd", "choices"}, "with distribution = \"uniform\" (it takes min and max)");
      bounds(true);
      break;
    case Distribution::Normal:
    case Distribution::Lognormal: {
      forbid({"choices"}, "with this distribution (it takes mean, sd and optional min, max)");
      const bool log = in.distribution == Distribution::Lognormal;
      in.mean = log ? t.number("mean", kPositive) : t.number("mean", kAnyNumber);
      in.sd = t.number("sd", kPositive);
      if (t.get("min") || t.get("max")) bounds(false);
      if (log && t.get("min") && in.min < 0.0)
        t.get("min")->fail(fmt::format("got {}, expected a number >= 0 (a lognormal value is positive)",
                                       format_number(in.min)));
      break;
    }
    case Distribution::Choice: {
      forbid({"mean", "sd", "min", "max"}, "with distribution = \"choice\" (it takes choices)");
      const Field f = t.require("choices", {}, "an array of numbers or strings");
      const auto& array = read_array(f, "an array of numbers or strings");
      if (array.empty()) f.fail("got an empty array, expected at least one choice");
      for (std::size_t i = 0; i < array.size(); ++i)
        in.choices.push_back(read_choice_value(f.element(i, array[i])));
      break;
    }
  }
  if (const auto f = t.get("levels")) {
    if (method != SamplingMethod::Grid)
      f->fail(fmt::format("got {}, expected no 'levels' unless campaign.method = \"grid\"",
                          show(*f->node)));
    if (in.distribution == Distribution::Choice)
      f->fail(fmt::format("got {}, expected no 'levels' for a choice (its levels are its choices)",
                          show(*f->node)));
    in.levels = static_cast<int>(read_integer(*f, 1, 1000000));
  } else if (method == SamplingMethod::Grid) {
    if (in.distribution == Distribution::Choice)
      in.levels = static_cast<int>(in.choices.size());
    else
      t.fail_missing("levels", "missing 'levels' (an integer >= 1): campaign.method = \"grid\" "
                               "takes that many values of each input");
  }
  return in;
}

}  // namespace

CampaignSpec parse_campaign(std::string_view toml_text, const std::string& file_name) {
  const Context ctx{file_name};
  const DocumentRules rules{.max_depth = 16, .depth_note = "a campaign needs at most 3",
                            .what = "campaign"};
  return read_document(toml_text, ctx, rules, [&](const Table& root) {
    root.allow_only({"campaign", "set", "inputs", "binning"});
    CampaignSpec c;
    c.file = file_name;
    const auto section = root.get("campaign");
    if (!section)
      root.fail_missing("campaign", "missing required section [campaign] (with 'scenario', "
                                    "'samples' and 'outputs')");
    const Table t = read_table(*section);
    c.where = t.where();
    t.allow_only({"name", "scenario", "method", "samples", "seed", "outputs"});
    c.name = t.get("name") ? read_name(*t.get("name"), "campaign name")
                           : std::filesystem::path(file_name).stem().string();
    const Field scenario = t.require("scenario", {}, "the base scenario's file name");
    c.scenario = read_string(scenario, "the base scenario's file name (relative to this file)");
    if (c.scenario.empty()) scenario.fail("got \"\", expected the base scenario's file name");
    if (std::filesystem::path(c.scenario).is_relative())
      c.scenario = (std::filesystem::path(file_name).parent_path() / c.scenario).lexically_normal().string();
    if (const auto f = t.get("method")) c.method = read_named(*f, kMethodNames);
    c.seed = static_cast<std::uint64_t>(t.get("seed") ? read_integer(*t.get("seed"), 0, INT64_MAX) : 0);

    const Field outputs = t.require("outputs", {}, "an array of output names");
    const auto& names = read_array(outputs, "an array of output names (docs/campaigns.md)");
    if (names.empty()) outputs.fail("got an empty array, expected at least one output name");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const Field f = outputs.element(i, names[i]);
      std::string name = read_name(f, "output name");
      if (std::find(c.outputs.begin(), c.outputs.end(), name) != c.outputs.end())
        f.fail(fmt::format("got {} a second time, expected each output once", quote(name)));
      c.outputs.push_back(std::move(name));
    }

    if (const auto f = root.get("set")) {
      const Table set = read_table(*f, "a table of \"path\" = value");
      for (const auto& [key, node] : set.raw()) {
        const Field v = *set.get(key.str());
        c.fixed.push_back({std::string(key.str()), read_choice_value(v), v.where()});
      }
    }
    for_each_entry(root, "inputs", [&](const Table& e) { c.inputs.push_back(read_input(e, c.method)); });
    if (c.inputs.empty())
      root.fail_missing("inputs", "missing [[inputs]]: a campaign varies at least one key of its scenario");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < c.inputs.size(); ++i) {
      const auto& in = c.inputs[i];
      for (const auto& out : c.outputs)
        if (out == in.name)
          throw InputError(in.where, fmt::format("inputs[{}].name", i),
                           fmt::format("got {}, expected a name that is not also an output's", quote(in.name)));
      if (!seen.insert(in.name).second)
        throw InputError(in.where, fmt::format("inputs[{}].name", i),
                         fmt::format("got {} a second time, expected each input's name once (give "
                                     "'name' to inputs of the same path)", quote(in.name)));
      for (const auto& f : c.fixed)
        if (f.path == in.path)
          throw InputError(in.where, fmt::format("inputs[{}].path", i),
                           fmt::format("got {}, which [set] fixes already: expected a path that is "
                                       "not also in [set]", quote(in.path)));
      for (std::size_t j = 0; j < i; ++j)
        if (c.inputs[j].path == in.path)
          throw InputError(in.where, fmt::format("inputs[{}].path", i),
                           fmt::format("got {}, which inputs[{}] varies already: expected each "
                                       "path once", quote(in.path), j));
    }

    if (c.method == SamplingMethod::Grid) {
      if (const auto f = t.get("samples"))
        f->fail(fmt::format("got {}, expected no 'samples' with method = \"grid\" (it runs the "
                            "product of the inputs' levels)", show(*f->node)));
      double product = 1.0;
      for (const auto& in : c.inputs) product *= in.levels;
      if (product > 1e9)
        throw InputError(c.where, "campaign.method",
                         fmt::format("the grid has {} samples, expected at most 1e9", format_number(product)));
      c.samples = static_cast<std::int64_t>(product);
    } else {
      c.samples = read_integer(t.require("samples", {}, "an integer >= 1"), 1, 1000000000);
    }

    for_each_entry(root, "binning", [&](const Table& e) {
      e.allow_only({"input", "edges"});
      CampaignBinning b;
      b.where = e.where();
      const Field input = e.require("input", {}, "an input's name");
      b.input = read_string(input, "an input's name");
      const auto found = std::find_if(c.inputs.begin(), c.inputs.end(),
                                      [&](const CampaignInput& in) { return in.name == b.input; });
      std::vector<std::string> defined;
      for (const auto& in : c.inputs) defined.push_back(in.name);
      if (found == c.inputs.end()) fail_unknown_name(input, "input", b.input, defined);
      if (found->distribution == Distribution::Choice &&
          std::holds_alternative<std::string>(found->choices.front()))
        input.fail(fmt::format("got {}, expected a numeric input (its choices are words)", quote(b.input)));
      const Field edges = e.require("edges", {}, "an array of increasing numbers");
      const auto& a = read_array(edges, "an array of at least 2 increasing numbers");
      if (a.size() < 2) edges.fail(fmt::format("got {}, expected at least 2 increasing numbers", show(*edges.node)));
      for (std::size_t i = 0; i < a.size(); ++i) {
        const Field f = edges.element(i, a[i]);
        const double x = read_number(f);
        if (!b.edges.empty() && !(x > b.edges.back()))
          f.fail(fmt::format("got {}, expected a number > {} (edges increase)", format_number(x),
                             format_number(b.edges.back())));
        b.edges.push_back(x);
      }
      c.binning.push_back(std::move(b));
    });
    return c;
  });
}

CampaignSpec parse_campaign_file(const std::string& path) {
  return parse_campaign(read_text_file(path, "campaign file", "a TOML file", SourceLocation{path, 0, 0}),
                        path);
}

}  // namespace stemdem
