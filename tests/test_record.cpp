// A sample's record as one JSON line and back (campaign/record.cpp): bit for bit, with NaN,
// infinities and words.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "campaign/record.hpp"

namespace {

using namespace stemdem;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SampleRecord, RoundTripsThroughItsJsonLineBitForBit) {
  SampleRecord r;
  r.index = 123456789012;
  r.seed = 0xe220a8397b1dcdafULL;  // above 2^63: an unsigned 64-bit number
  r.status = SampleStatus::SimulationError;
  r.error = "unstable: \"NaN\" at step 12\nsecond line";
  r.inputs = {0.1, 1.0 / 3.0, std::string("anchored"), 5e-324, -0.0};
  r.outputs = {std::numeric_limits<double>::quiet_NaN(), HUGE_VAL, -HUGE_VAL, std::string("stopped"),
               std::string("nan")};
  r.wall_seconds = 0.125;
  r.worker = "node7/1234/5678";
  const std::string line = to_json_line(r);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "one line";
  const SampleRecord back = from_json_line(line);
  EXPECT_EQ(back.index, r.index);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.error, r.error);
  ASSERT_EQ(back.inputs.size(), r.inputs.size());
  for (std::size_t i = 0; i < r.inputs.size(); ++i) {
    if (const auto* s = std::get_if<std::string>(&r.inputs[i]))
      EXPECT_EQ(std::get<std::string>(back.inputs[i]), *s);
    else
      EXPECT_TRUE(same_bits(std::get<double>(back.inputs[i]), std::get<double>(r.inputs[i]))) << i;
  }
  EXPECT_TRUE(std::isnan(std::get<double>(back.outputs[0])));
  EXPECT_EQ(std::get<double>(back.outputs[1]), HUGE_VAL);
  EXPECT_EQ(std::get<double>(back.outputs[2]), -HUGE_VAL);
  EXPECT_EQ(std::get<std::string>(back.outputs[3]), "stopped");
  EXPECT_EQ(std::get<std::string>(back.outputs[4]), "nan") << "the word \"nan\" stays a word";
  EXPECT_EQ(back.wall_seconds, 0.125);
  EXPECT_EQ(back.worker, r.worker);
  EXPECT_EQ(to_json_line(back), line);
}

TEST(SampleRecord, ALineThatIsNotAWholeRecordIsRefused) {
  SampleRecord r;
  const std::string line = to_json_line(r);
  EXPECT_THROW(from_json_line(line.substr(0, line.size() / 2)), std::runtime_error);
  EXPECT_THROW(from_json_line("{\"index\": 1}"), std::runtime_error);
  std::string bad_status = line;
  bad_status.replace(bad_status.find("\"ok\""), 4, "\"fine\"");
  EXPECT_THROW(from_json_line(bad_status), std::runtime_error);
}

}  // namespace
