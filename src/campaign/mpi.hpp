#pragma once
// The MPI transport of a campaign's samples: rank 0 hands out the pending indices one at a time
// to whichever worker thread asks (its own and the other ranks'), and collects the records. It
// knows nothing of what a sample is (a SampleRunner and a SampleRecord's JSON line).
// Without MPI in the build (STEMDEM_HAVE_MPI undefined) everything here but mpi_built() throws.
#include <cstdint>
#include <functional>
#include <vector>

#include "campaign/execute.hpp"
#include "campaign/record.hpp"

namespace stemdem {

// True when this build has MPI (STEMDEM_HAVE_MPI).
bool mpi_built();

// MPI_Init_thread (MPI_THREAD_MULTIPLE requested, at least MPI_THREAD_SERIALIZED required: the
// worker threads of a rank call MPI one at a time) and MPI_Finalize; one per process. Throws
// std::runtime_error when MPI is already initialised, gives too low a thread level, or is not
// built in.
class MpiSession {
 public:
  MpiSession();                            // MPI_Init_thread(nullptr, nullptr, ...)
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // MPI_Abort of every rank with this exit code: for an error on one rank (a ledger it cannot
  // write) that the others would wait on.
  [[noreturn]] void abort(int code) const;

 private:
  void init(int* argc, char*** argv);
  int rank_ = 0;
  int size_ = 1;
};

// Called on every rank (collective over MPI_COMM_WORLD). Rank 0 hands out the indices of
// `pending` (ignored on the other ranks) in order, one at a time, to whichever worker asks: its
// own `jobs` worker threads and the `jobs` threads of every other rank (run_workers). on_record
// is called on rank 0 only, one call at a time, with every finished record. Returns on every
// rank once all pending samples are recorded.
// Failures: an exception from run_one (on any rank) or on_record stops the hand-out; the other
// workers finish their current sample (its record still goes to on_record unless on_record was
// what failed), every rank returns, and throws: the rank where it happened rethrows it, rank 0
// rethrows it (or a std::runtime_error naming the rank), the others throw std::runtime_error.
// Uses the tags of MPI_COMM_WORLD from 1 to 100 + 10000: no other messages may be in flight.
void run_samples_mpi(const MpiSession& session, const std::vector<std::int64_t>& pending, int jobs,
                     const SampleRunner& run_one,
                     const std::function<void(SampleRecord)>& on_record);

}  // namespace stemdem
