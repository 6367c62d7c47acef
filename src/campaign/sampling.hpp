#pragma once
// The values of each sample of a campaign (docs/campaigns.md, "Sampling"). Everything is a
// function of the campaign seed and the sample index alone (and, for the Latin hypercube, the
// sample count), so that a sample draws the same values whichever worker, rank or shard runs it,
// and whatever ran before:
//   the sample's seed  s_i = mix(seed, i)                   (mix: SplitMix64's finaliser)
//   a uniform number   u_{i,k} = (mix(s_i, k) >> 11 + 0.5) 2^-53 in (0, 1), k the input's index
//   a value            x = F^-1(u) of the input's distribution (truncated: F^-1(F(a) + u (F(b) - F(a))))
//   Latin hypercube    u_{i,k} = (pi_k(i) + mix-uniform) / N, pi_k a permutation of 0..N-1 drawn
//                      from the campaign seed (Fisher-Yates)
//   grid               the levels in mixed radix, the first input varying slowest
// The quantiles of the normal and lognormal come from Boost.Math.
#include <cstdint>
#include <vector>

#include "campaign/spec.hpp"

namespace stemdem {

std::uint64_t sample_seed(std::uint64_t campaign_seed, std::int64_t index);

// Precomputed once per campaign (the Latin hypercube's permutations); then values() is cheap.
class CampaignSampler {
 public:
  explicit CampaignSampler(const CampaignSpec& campaign);
  // The inputs' values of sample `index` in [0, campaign.samples), in campaign.inputs order.
  std::vector<CampaignValue> values(std::int64_t index) const;

 private:
  const CampaignSpec* campaign_;
  std::vector<std::vector<std::int64_t>> strata_;  // Latin hypercube: per input, pi_k
};

// The grid levels of an input (its choices, or `levels` numbers evenly spaced over [min, max]).
std::vector<CampaignValue> grid_levels(const CampaignInput& input);

}  // namespace stemdem
