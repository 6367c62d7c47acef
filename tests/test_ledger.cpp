// The ledger of a campaign's finished samples (campaign/ledger.cpp): records kept across opens,
// a torn last line cut, another campaign's file refused, a damaged line refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "campaign/ledger.hpp"
#include "test_support.hpp"

namespace {

using ::testing::HasSubstr;
using namespace stemdem;
using stemdem::test::lines_of;
using stemdem::test::read_text;
using stemdem::test::TempDir;
using stemdem::test::write_text;

SampleRecord record(std::int64_t i) {
  SampleRecord r;
  r.index = i;
  r.seed = 7 * static_cast<std::uint64_t>(i);
  r.inputs = {0.5 * static_cast<double>(i)};
  r.outputs = {std::string("stopped")};
  return r;
}

TEST(Ledger, KeepsItsRecordsAcrossOpens) {
  const TempDir dir;
  const std::string folder = (dir.path() / "c").string();
  {
    Ledger ledger(folder, "c", 42);
    EXPECT_TRUE(ledger.records().empty());
    ledger.append(record(3));
    ledger.append(record(0));
  }
  Ledger again(folder, "c", 42);
  EXPECT_EQ(again.dropped_lines(), 0);
  ASSERT_EQ(again.records().size(), 2u);
  EXPECT_TRUE(again.has(0));
  EXPECT_TRUE(again.has(3));
  EXPECT_FALSE(again.has(1));
  EXPECT_EQ(again.records().at(3).seed, 21u);
  again.append(record(1));
  const auto lines = lines_of(read_text(again.path()));
  ASSERT_EQ(lines.size(), 4u) << "a header, then one line per record in the order they finished";
  EXPECT_THAT(lines[0], HasSubstr("\"fingerprint\":\"000000000000002a\""));
  EXPECT_THAT(lines[1], HasSubstr("\"index\":3"));
  EXPECT_EQ(Ledger::read(again.path(), 42).size(), 3u);
}

TEST(Ledger, CutsATornLastLine) {
  const TempDir dir;
  const std::string folder = (dir.path() / "c").string();
  std::string whole;
  {
    Ledger ledger(folder, "c", 1);
    ledger.append(record(0));
    ledger.append(record(1));
    whole = read_text(ledger.path());
  }
  const std::string cut = whole.substr(0, whole.size() - 10);  // the last line without its end
  write_text(std::filesystem::path(folder) / "samples.jsonl", cut);
  Ledger ledger(folder, "c", 1);
  EXPECT_EQ(ledger.dropped_lines(), 1);
  EXPECT_EQ(ledger.records().size(), 1u);
  EXPECT_FALSE(ledger.has(1));
  ledger.append(record(1));
  EXPECT_EQ(read_text(ledger.path()), whole) << "the torn line is gone, the new one whole";
}

TEST(Ledger, RefusesAnotherCampaignsFileAndADamagedOne) {
  const TempDir dir;
  const std::string folder = (dir.path() / "c").string();
  { Ledger(folder, "c", 1).append(record(0)); }
  try {
    Ledger other(folder, "c", 2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds the samples of another campaign"));
  }
  EXPECT_THROW(Ledger::read((std::filesystem::path(folder) / "samples.jsonl").string(), 2), InputError);
  const auto path = std::filesystem::path(folder) / "samples.jsonl";
  write_text(path, read_text(path) + "{\"index\": oops}\n" + "{}\n");
  try {
    Ledger damaged(folder, "c", 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("line 3 is not a sample record"));
  }
  write_text(path, "index,seed\n0,1\n");
  EXPECT_THROW(Ledger(folder, "c", 1), InputError) << "not a ledger at all";
}

}  // namespace
