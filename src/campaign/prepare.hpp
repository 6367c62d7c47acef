#pragma once
// A campaign ready to run: its spec, its base scenario's document, its sampler and its output
// readers, all checked before any sample runs (docs/campaigns.md, "Checks"):
//   every varied path exists in the base scenario and names a number, a word or a vector;
//   every value the input can take at its ends (min and max, the choices, the grid's levels, the
//   mean of an unbounded normal) makes a scenario that parses;
//   the base scenario compiles (without its settling) and every output names something it has.
// Then run_sample(i) builds sample i's scenario, compiles and runs it, and never throws.
#include <cstdint>
#include <csignal>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "campaign/outputs.hpp"
#include "campaign/overrides.hpp"
#include "campaign/record.hpp"
#include "campaign/sampling.hpp"
#include "campaign/spec.hpp"

namespace stemdem {

struct PreparedCampaign {
  CampaignSpec spec;
  std::string scenario_text;  // the base scenario's file, as read
  toml::table base_document;
  std::vector<KeyTarget> targets;       // per input
  std::vector<OutputReader> outputs;    // per output
  std::vector<bool> output_words;       // per output: a word (verdict) or a number
  std::uint64_t fingerprint = 0;        // of the campaign's and the base scenario's text (ledger)
  CampaignSampler sampler;
  // Read by the runs (every 1024 steps): non-zero stops them; the sample is then not recorded.
  const volatile std::sig_atomic_t* stop_requested = nullptr;

  explicit PreparedCampaign(CampaignSpec s) : spec(std::move(s)), sampler(spec) {}
  PreparedCampaign(const PreparedCampaign&) = delete;
};

// Reads the base scenario and checks everything; InputError at the campaign file's key otherwise.
// campaign_text: the campaign file's text (for the fingerprint).
std::unique_ptr<PreparedCampaign> prepare_campaign(CampaignSpec spec, const std::string& campaign_text);

// The scenario document of sample `index` with `values` in it (kinetic energies turned into
// speeds); throws InputError / std::invalid_argument when a value does not fit.
toml::table sample_document(const PreparedCampaign& campaign, const std::vector<CampaignValue>& values);

// Runs sample `index`. The record's status says how it ended (Interrupted when stop_requested
// stopped it: not to be recorded).
SampleRecord run_sample(const PreparedCampaign& campaign, std::int64_t index);

}  // namespace stemdem
