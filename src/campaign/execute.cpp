// run_workers: `jobs` threads draining one dispatcher. A sample should not throw (its error goes
// into its record); if one does anyway, the threads stop taking work, all are joined, and the
// first exception is rethrown here, so that a bug never leaves a thread running or the process
// terminating from a thread.
#include "campaign/execute.hpp"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace stemdem {

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}


void run_workers(int jobs, const SampleDispatch& dispatch, const SampleRunner& run_one) {
  if (jobs < 1) throw std::invalid_argument("run_workers: jobs = " + std::to_string(jobs) + ", expected >= 1");
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr first_error;
  auto work = [&] {
    try {
      while (!failed.load()) {
        const auto index = dispatch.next();
        if (!index) break;
        dispatch.done(run_one(*index));
      }
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!first_error) first_error = std::current_exception();
      failed.store(true);
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(jobs));
  try {
    for (int t = 0; t < jobs; ++t) threads.emplace_back(work);
  } catch (...) {
    // Could not start a thread: stop the ones running, then report.
    failed.store(true);
    for (auto& thread : threads) thread.join();
    throw;
  }
  for (auto& thread : threads) thread.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace stemdem
