// The result files of a campaign from its records (campaign/report.cpp), on records made by hand:
// the rows of results.csv (empty cells, quoting), the counts and failures, the class
// probabilities per bin (the edges' rule, the last bin closed), the numeric summaries and the
// rank correlations against values computed by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "campaign/parse.hpp"
#include "campaign/report.hpp"
#include "campaign/statistics.hpp"
#include "physics_fixtures.hpp"
#include "test_support.hpp"

namespace {

using ::testing::HasSubstr;
using namespace stemdem;
using stemdem::test::lines_of;
using stemdem::test::read_text;
using stemdem::test::TempDir;
using stemdem::test::write_text;


const char* kCampaign = R"([campaign]
scenario = "base.toml"
samples = 6
outputs = ["failure", "broken_bonds"]
[[inputs]]
name = "mor"
path = "materials.spruce.modulus_of_rupture"
distribution = "uniform"
min = 0
max = 30
[[binning]]
input = "mor"
edges = [0, 10, 20]
)";

SampleRecord record(std::int64_t i, double mor, const std::string& failure, double bonds) {
  SampleRecord r;
  r.index = i;
  r.seed = 100 + static_cast<std::uint64_t>(i);
  r.inputs = {mor};
  r.outputs = {failure, bonds};
  return r;
}

class Report : public ::testing::Test {
 protected:
  void SetUp() override {
    write_text(dir_ / "base.toml", stemdem::test::kSmallScenario);
    // The ends 0 and 30 Pa of MOR do not fit a stem (MOR > 0): the report does not run the
    // scenario, so its checks are skipped here by a campaign of valid ends, then the range is
    // widened for the binning (the report reads only the spec).
    std::string text = kCampaign;
    text.replace(text.find("min = 0"), 7, "min = 1");
    campaign_ = prepare_campaign(parse_campaign(text, (dir_ / "c.toml").string()), text);
    campaign_->spec.inputs[0].min = 0.0;
  }
  const TempDir temp_;
  const std::filesystem::path dir_ = temp_.path();
  std::unique_ptr<PreparedCampaign> campaign_;
};

TEST_F(Report, TheRowsCountsAndProbabilities) {
  std::map<std::int64_t, SampleRecord> records;
  records.emplace(0, record(0, 0.0, "intact", 0));     // bin [0, 10)
  records.emplace(1, record(1, 5.0, "broken", 1));     // bin [0, 10)
  records.emplace(2, record(2, 10.0, "broken", 2));    // bin [10, 20]: the edge opens the next bin
  records.emplace(3, record(3, 20.0, "broken", 3));    // bin [10, 20]: the last bin is closed
  SampleRecord failed = record(4, 25.0, "", std::numeric_limits<double>::quiet_NaN());
  failed.status = SampleStatus::SimulationError;
  failed.error = "unstable, \"NaN\"\nat step 3";
  records.emplace(4, failed);
  // Sample 5 is not recorded.
  const CampaignCounts counts = write_campaign_results(dir_.string(), *campaign_, records, ShardSelection{});
  EXPECT_EQ(counts.samples, 6);
  EXPECT_EQ(counts.recorded, 5);
  EXPECT_EQ(counts.ok, 4);
  EXPECT_EQ(counts.failed, 1);

  const auto rows = lines_of(read_text(dir_ / "results.csv"));
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], "index,seed,mor,failure,broken_bonds,status,error");
  EXPECT_EQ(rows[1], "0,100,0,intact,0,ok,");
  EXPECT_EQ(rows[5], "4,104,25,,,simulation_error,\"unstable, \"\"NaN\"\" at step 3\"");

  const auto j = nlohmann::json::parse(read_text(dir_ / "campaign.json"));
  EXPECT_EQ(j["failures"].size(), 1u);
  EXPECT_EQ(j["failures"][0]["index"], 4);
  // Over all ok samples: 3 broken of 4.
  const auto& all = j["classes"]["failure"];
  EXPECT_EQ(all["n"], 4);
  EXPECT_EQ(all["classes"]["broken"]["k"], 3);
  const ProportionInterval w = wilson_interval(3, 4);
  EXPECT_DOUBLE_EQ(all["classes"]["broken"]["p"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(all["classes"]["broken"]["low"].get<double>(), w.low);
  EXPECT_DOUBLE_EQ(all["classes"]["broken"]["high"].get<double>(), w.high);
  // Per bin of MOR: [0, 10) holds 0 and 5, [10, 20] holds 10 and 20; the failed 25 is in none.
  ASSERT_EQ(j["probabilities"].size(), 1u);
  const auto& bins = j["probabilities"][0]["bins"];
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_EQ(bins[0]["n"], 2);
  EXPECT_EQ(bins[0]["classes"]["broken"]["k"], 1);
  EXPECT_EQ(bins[1]["n"], 2);
  EXPECT_EQ(bins[1]["classes"]["broken"]["k"], 2);
  EXPECT_EQ(bins[1]["classes"]["intact"]["k"], 0);
  // broken_bonds 0, 1, 2, 3: mean 1.5, sd sqrt(5/3), median 1.5.
  const auto& bonds = j["numeric"]["broken_bonds"];
  EXPECT_EQ(bonds["count"], 4);
  EXPECT_DOUBLE_EQ(bonds["mean"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(bonds["sd"].get<double>(), std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(bonds["q50"].get<double>(), 1.5);
  // MOR 0, 5, 10, 20 against bonds 0, 1, 2, 3: monotone, rho = 1; the indicator of "broken"
  // (0, 1, 1, 1) has ranks (1, 3, 3, 3) against (1, 2, 3, 4): rho = sqrt(3/5) = 0.7746.
  EXPECT_DOUBLE_EQ(j["sensitivity"]["broken_bonds"]["mor"].get<double>(), 1.0);
  EXPECT_NEAR(j["sensitivity"]["failure"]["broken"]["mor"].get<double>(), std::sqrt(0.6), 1e-12);
}

TEST_F(Report, AShardCountsItsOwnSamplesOnly) {
  std::map<std::int64_t, SampleRecord> records;
  for (std::int64_t i : {1, 4}) records.emplace(i, record(i, 5.0, "intact", 0));
  const CampaignCounts counts = write_campaign_results(dir_.string(), *campaign_, records, ShardSelection{2, 3});
  EXPECT_EQ(counts.samples, 2) << "shard 2 of 3 of 6 samples: 1 and 4";
  EXPECT_EQ(counts.recorded, 2);
  const auto j = nlohmann::json::parse(read_text(dir_ / "campaign.json"));
  EXPECT_EQ(j["shard"], "2/3");
}

}  // namespace
