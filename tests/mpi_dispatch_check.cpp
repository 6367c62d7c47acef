// The MPI transport (campaign/mpi.hpp) across real ranks, run by mpirun (tests/CMakeLists.txt):
//   mpi_dispatch_check JOBS ok               : 50 pending indices in a scrambled order; rank 0
//       checks each is recorded exactly once, with the outputs run_one gave it (the index, and
//       the rank that ran it), that on_record never ran twice at once, and that with more than
//       one rank more than one rank did work;
//   mpi_dispatch_check JOBS run_one_throws   : the 10th index handed out throws on whichever rank
//       runs it; every rank must return from run_samples_mpi by an exception (no hang), rank 0's
//       naming the sample;
//   mpi_dispatch_check JOBS on_record_throws : on_record throws at its 20th record; every rank
//       must return by an exception, rank 0's being on_record's.
// Rank 0 prints OK and exits 0 when the checks pass; any rank exits 1 otherwise.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "campaign/mpi.hpp"

namespace {

constexpr int kCount = 50;
constexpr std::int64_t kFirst = 1000;

// kFirst + (37 i mod 50): a permutation of kFirst .. kFirst+49 (37 is prime to 50), not sorted.
std::vector<std::int64_t> scrambled() {
  std::vector<std::int64_t> pending;
  for (int i = 0; i < kCount; ++i) pending.push_back(kFirst + (37 * i) % kCount);
  return pending;
}

int check(const stemdem::MpiSession& session, int jobs, const std::string& mode) {
  const int rank = session.rank();
  const std::vector<std::int64_t> pending = scrambled();
  const std::int64_t throwing_index = pending[9];
  const stemdem::SampleRunner run_one = [&](std::int64_t index) {
    if (mode == "run_one_throws" && index == throwing_index)
      throw std::runtime_error("sample " + std::to_string(index) + " threw");
    // Slow enough that the other ranks' requests arrive before rank 0's worker takes it all.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stemdem::SampleRecord record;
    record.index = index;
    record.seed = static_cast<std::uint64_t>(index) * 7U;
    record.outputs = {static_cast<double>(index), static_cast<double>(rank), "rank " + std::to_string(rank)};
    record.worker = "rank " + std::to_string(rank);
    return record;
  };
  std::map<std::int64_t, int> times;     // index -> how often recorded
  std::set<int> ranks_that_worked;
  std::vector<std::string> problems;
  std::atomic<int> in_on_record{0};
  int records = 0;
  const auto on_record = [&](stemdem::SampleRecord record) {
    if (in_on_record.fetch_add(1) != 0) problems.push_back("on_record ran twice at once");
    std::this_thread::sleep_for(std::chrono::microseconds(300));  // widens any overlap
    ++records;
    ++times[record.index];
    const double* index_out = std::get_if<double>(&record.outputs.at(0));
    const double* rank_out = std::get_if<double>(&record.outputs.at(1));
    if (!index_out || *index_out != static_cast<double>(record.index) ||
        record.seed != static_cast<std::uint64_t>(record.index) * 7U)
      problems.push_back("record " + std::to_string(record.index) + " came back altered");
    if (rank_out) ranks_that_worked.insert(static_cast<int>(*rank_out));
    in_on_record.fetch_sub(1);
    if (mode == "on_record_throws" && records == 20) throw std::runtime_error("on_record threw");
  };

  std::string error;
  try {
    run_samples_mpi(session, rank == 0 ? pending : std::vector<std::int64_t>{}, jobs, run_one, on_record);
  } catch (const std::exception& e) {
    error = e.what();
  }

  if (mode == "ok") {
    if (!error.empty()) {
      std::fprintf(stderr, "rank %d: run_samples_mpi threw: %s\n", rank, error.c_str());
      return 1;
    }
    if (rank != 0) return 0;
    for (const auto index : pending)
      if (times[index] != 1)
        problems.push_back("index " + std::to_string(index) + " recorded " + std::to_string(times[index]) + " times");
    if (times.size() != pending.size()) problems.push_back(std::to_string(times.size()) + " distinct indices recorded");
    if (session.size() > 1 && ranks_that_worked.size() < 2)
      problems.push_back("only " + std::to_string(ranks_that_worked.size()) + " rank(s) did work over " +
                         std::to_string(session.size()));
  } else {
    if (error.empty()) {
      std::fprintf(stderr, "rank %d: run_samples_mpi returned, expected an exception (%s)\n", rank, mode.c_str());
      return 1;
    }
    const std::string expected = mode == "run_one_throws"
                                     ? "sample " + std::to_string(throwing_index) + " threw"
                                     : std::string("on_record threw");
    if (rank == 0 && error.find(expected) == std::string::npos)
      problems.push_back("rank 0 threw \"" + error + "\", expected it to contain \"" + expected + "\"");
    std::fprintf(stderr, "rank %d returned by: %s\n", rank, error.c_str());
    if (rank != 0) return 0;
  }
  for (const auto& p : problems) std::fprintf(stderr, "rank 0: %s\n", p.c_str());
  if (!problems.empty()) return 1;
  std::printf("OK: %d ranks x %d jobs, mode %s, %d records, ranks that worked: %zu\n", session.size(), jobs,
              mode.c_str(), records, ranks_that_worked.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  stemdem::MpiSession session(argc, argv);
  if (argc != 3) {
    std::fprintf(stderr, "usage: mpi_dispatch_check JOBS ok|run_one_throws|on_record_throws\n");
    return 2;
  }
  return check(session, std::stoi(argv[1]), argv[2]);
}
