// Tests of run_workers (campaign/execute.hpp): every index of a dispatcher is run exactly once
// whatever the number of threads, and a sample that throws (which a SampleRunner must not do)
// stops the hand-out and comes back to the caller instead of hanging or terminating.
#include "campaign/execute.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace stemdem {
namespace {

// Hands out 0 .. count-1 and tallies what comes back, from any thread.
struct CountingDispatch {
  explicit CountingDispatch(std::int64_t n) : count(n), done_times(static_cast<std::size_t>(n), 0) {}

  SampleDispatch dispatch() {
    SampleDispatch d;
    d.next = [this]() -> std::optional<std::int64_t> {
      const std::lock_guard lock(mutex);
      if (handed >= count) return std::nullopt;
      return handed++;
    };
    d.done = [this](SampleRecord record) {
      const std::lock_guard lock(mutex);
      ++done_times.at(static_cast<std::size_t>(record.index));
      ++done_count;
    };
    return d;
  }

  std::mutex mutex;
  std::int64_t count;
  std::int64_t handed = 0;
  std::int64_t done_count = 0;
  std::vector<int> done_times;
};

class RunWorkers : public ::testing::TestWithParam<int> {};

TEST_P(RunWorkers, EveryIndexIsRunExactlyOnce) {
  const int jobs = GetParam();
  CountingDispatch counting(100);
  std::mutex threads_mutex;
  std::set<std::thread::id> threads;
  const SampleRunner run_one = [&](std::int64_t index) {
    {
      const std::lock_guard lock(threads_mutex);
      threads.insert(std::this_thread::get_id());
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));  // lets the threads interleave
    SampleRecord record;
    record.index = index;
    return record;
  };
  run_workers(jobs, counting.dispatch(), run_one);
  EXPECT_EQ(counting.handed, 100);
  EXPECT_EQ(counting.done_count, 100);
  for (std::size_t i = 0; i < counting.done_times.size(); ++i)
    EXPECT_EQ(counting.done_times[i], 1) << "index " << i;
  EXPECT_GE(threads.size(), 1U);
  EXPECT_LE(threads.size(), static_cast<std::size_t>(jobs));
  EXPECT_EQ(threads.count(std::this_thread::get_id()), 0U) << "samples run on worker threads";
}

TEST_P(RunWorkers, AThrowingSampleIsRethrownAndStopsTheHandOut) {
  const int jobs = GetParam();
  CountingDispatch counting(100);
  const SampleRunner run_one = [&](std::int64_t index) -> SampleRecord {
    if (index == 10) throw std::logic_error("sample 10 threw");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    SampleRecord record;
    record.index = index;
    return record;
  };
  try {
    run_workers(jobs, counting.dispatch(), run_one);
    FAIL() << "expected the sample's exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "sample 10 threw");
  }
  // The hand-out stopped well before the end (each other thread takes at most one more index
  // after the throw, at 1 ms a sample), and every index handed out but the thrown one was done.
  EXPECT_LT(counting.handed, 100);
  EXPECT_EQ(counting.done_count, counting.handed - 1);
  EXPECT_EQ(counting.done_times[10], 0);
  if (jobs == 1) {
    EXPECT_EQ(counting.handed, 11);  // one thread: 0..9 done, 10 thrown, no more
  }
}

INSTANTIATE_TEST_SUITE_P(Jobs, RunWorkers, ::testing::Values(1, 2, 4));

TEST(RunWorkersArguments, NoJobsIsAnError) {
  CountingDispatch counting(3);
  EXPECT_THROW(run_workers(0, counting.dispatch(), [](std::int64_t) { return SampleRecord{}; }),
               std::invalid_argument);
  EXPECT_EQ(counting.handed, 0);
}

TEST(RunWorkersArguments, AThrowingDoneIsRethrown) {
  CountingDispatch counting(100);
  SampleDispatch dispatch = counting.dispatch();
  const auto tally = dispatch.done;
  dispatch.done = [&](SampleRecord record) {
    if (record.index == 5) throw std::runtime_error("ledger full");
    tally(std::move(record));
  };
  EXPECT_THROW(run_workers(2, dispatch, [](std::int64_t i) {
                 std::this_thread::sleep_for(std::chrono::milliseconds(1));
                 SampleRecord r;
                 r.index = i;
                 return r;
               }),
               std::runtime_error);
  EXPECT_LT(counting.handed, 100);
}

}  // namespace
}  // namespace stemdem
