#pragma once
// The files of a campaign's folder (docs/campaigns.md, "Results"), from its records:
//   results.csv    one row per sample: index, seed, the inputs, the outputs, status, error
//   timings.csv    index, wall_seconds, worker: how long each sample took where (not in
//                  results.csv, which is the same bytes whatever ran it)
//   campaign.json  the campaign as run, counts, failures, version, and the statistics: for word
//                  outputs (the verdict) the probability of each class over all samples and per
//                  bin of each numeric input with Wilson 95 % intervals; for numeric outputs
//                  mean, sd, 5/50/95 % quantiles; Spearman's rank correlation of each numeric
//                  output (and of each class's indicator) with each numeric input.
// Statistics are over the samples with status "ok".
#include <cstdint>
#include <map>
#include <string>

#include "campaign/prepare.hpp"

namespace stemdem {

struct CampaignCounts {
  std::int64_t samples = 0;   // in the campaign (or the shard)
  std::int64_t recorded = 0;  // of them, recorded
  std::int64_t ok = 0;
  std::int64_t failed = 0;
};

struct ShardSelection {
  int index = 1;  // 1-based
  int count = 1;
  bool active() const { return count > 1; }
  // Sample i belongs to shard I of N when i mod N = I - 1.
  bool holds(std::int64_t i) const { return i % count == index - 1; }
};

// Writes the three files into folder (atomically each); returns the counts.
CampaignCounts write_campaign_results(const std::string& folder, const PreparedCampaign& campaign,
                                      const std::map<std::int64_t, SampleRecord>& records,
                                      const ShardSelection& shard);

}  // namespace stemdem
