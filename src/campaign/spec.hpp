#pragma once
// A campaign: many runs of one base scenario with some of its keys drawn or gridded
// (docs/campaigns.md). The campaign file is read into a CampaignSpec (campaign/parse.hpp); the
// values of each sample come from campaign/sampling.hpp and go into the base scenario's keys by
// path (campaign/overrides.hpp).
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "core/names.hpp"

namespace stemdem {

// A value of an input or an output: a number, or a word (a choice such as "anchored", a verdict).
using CampaignValue = std::variant<double, std::string>;

enum class Distribution {
  Uniform,    // on [min, max]
  Normal,     // mean, sd; truncated to [min, max] when they are given (else +-inf)
  Lognormal,  // of the value: mean, sd (> 0); truncated to [min, max] likewise
  Choice,     // one of `choices`, each equally likely
};

// How the campaign file and campaign.json name them.
inline constexpr std::array<NamedValue<Distribution>, 4> kDistributionNames{{
    {Distribution::Uniform, "uniform"},
    {Distribution::Normal, "normal"},
    {Distribution::Lognormal, "lognormal"},
    {Distribution::Choice, "choice"},
}};

struct CampaignInput {
  std::string name;  // the column in results.csv: `name`, or the path when no name is given
  // Dotted path into the base scenario: tables by key, arrays of tables by the entry's name
  // ("bodies.rock.velocity") or by index ("stems[0].diameter"), a vector's component by index
  // ("bodies.rock.position[2]"). The derived key "kinetic_energy" of a body sets the length of its
  // velocity (docs/campaigns.md).
  std::string path;
  Distribution distribution = Distribution::Uniform;
  double min = -std::numeric_limits<double>::infinity();  // bounds (uniform: required)
  double max = std::numeric_limits<double>::infinity();
  double mean = 0.0;  // normal, lognormal: of the value
  double sd = 0.0;    //   [same unit as the value] > 0
  std::vector<CampaignValue> choices;  // choice: the values, in the file's order
  // grid method: the levels of this input (choices, or `levels` values evenly spaced over
  // [min, max] for a uniform input); 0 with other methods.
  int levels = 0;
  bool integer = false;  // the base key is an integer: the drawn value is written as one
  SourceLocation where;
};

enum class SamplingMethod {
  Random,          // independent draws
  LatinHypercube,  // each input's range cut into `samples` strata of equal probability, one draw
                   // in each, the strata paired at random between inputs
  Grid,            // full factorial over the inputs' levels: samples = product of the levels
};

inline constexpr std::array<NamedValue<SamplingMethod>, 3> kMethodNames{{
    {SamplingMethod::Random, "random"},
    {SamplingMethod::LatinHypercube, "latin_hypercube"},
    {SamplingMethod::Grid, "grid"},
}};

// How the probabilities of a word output (the verdict) are tabulated: per bin of one input.
struct CampaignBinning {
  std::string input;          // an input's name
  std::vector<double> edges;  // increasing: bins [e0, e1), [e1, e2), ... [e_{n-1}, e_n]
  SourceLocation where;
};

// A value every sample gets: [set] "path" = value (a longer duration for the campaign, ...).
struct CampaignFixed {
  std::string path;
  CampaignValue value;
  SourceLocation where;
};

struct CampaignSpec {
  std::string file;      // the campaign file, as given
  std::string name;      // [campaign] name, default the file's stem
  std::string scenario;  // the base scenario's path (relative paths: to the campaign file's folder)
  SamplingMethod method = SamplingMethod::Random;
  std::int64_t samples = 0;  // grid: the product of the levels
  std::uint64_t seed = 0;
  std::vector<CampaignFixed> fixed;  // [set], in the file's order
  std::vector<CampaignInput> inputs;
  std::vector<std::string> outputs;  // names of campaign/outputs.hpp, in the file's order
  std::vector<CampaignBinning> binning;
  SourceLocation where;  // of the [campaign] table
};

}  // namespace stemdem
