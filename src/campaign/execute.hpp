#pragma once
// Running the samples of a campaign on worker threads, fed by a dispatcher: the local one (this
// process's pending samples) or MPI's (campaign/mpi.hpp). A sample never throws: its error is in
// its record.
#include <cstdint>
#include <functional>
#include <optional>

#include "campaign/record.hpp"

namespace stemdem {

// Runs one sample; must not throw (errors go into the record).
using SampleRunner = std::function<SampleRecord(std::int64_t index)>;

// What workers ask for and hand back; both are called from the worker threads, concurrently.
struct SampleDispatch {
  std::function<std::optional<std::int64_t>()> next;  // nullopt: no more work
  std::function<void(SampleRecord)> done;
};

// The cores this process may run on: its CPU affinity (what taskset, SLURM's --cpus-per-task and
// cgroup cpusets leave it), not the machine's count. The default number of workers.
int available_cores();

// `jobs` threads (>= 1), each: while next() gives an index, run it and hand the record to done().
// Returns when all threads are done.
void run_workers(int jobs, const SampleDispatch& dispatch, const SampleRunner& run_one);

}  // namespace stemdem
