// The MPI transport of campaign samples (campaign/mpi.hpp).
//
// Protocol on MPI_COMM_WORLD (strings of chars; rank 0 sends only replies, never unsolicited):
//   worker thread (rank r > 0, slot s) -> 0, tag kTagRequest: "s\n" + the JSON line of the
//     record it just finished (nothing before its first sample): "here is my record, give me work";
//   0 -> (r, s), tag kTagReplyBase + s: "W<index>" (work), "S" (no more work) or "A<reason>"
//     (stopped: a failure elsewhere);
//   rank r > 0 -> 0, tag kTagFailed, at most once, as soon as one of its workers throws: the
//     message (rank 0 then stops the hand-out and no longer waits for r's outstanding samples);
//   rank r > 0 -> 0, tag kTagDone, once, after all its threads have their last reply: "" or the
//     message of the exception its workers threw. It is r's last message.
// Rank 0 answers "S" only once the queue is empty and every handed-out sample is recorded (it
// holds those requests until then), so every rank returns with all samples recorded; it returns
// itself once its own workers are joined and every other rank has sent kTagDone, so no message
// to or from any rank is left pending.
// Waiting is by MPI_Iprobe and a 1 ms sleep, never a blocking receive: OpenMPI's blocking calls
// busy-spin and would take a core from the rank's own workers. Every MPI call of a rank > 0
// is under one mutex (MPI_THREAD_SERIALIZED suffices); on rank 0 only the main thread calls MPI.
#include "campaign/mpi.hpp"

#include <stdexcept>

#ifdef STEMDEM_HAVE_MPI

#include <mpi.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

namespace stemdem {
namespace {

constexpr int kTagRequest = 1;
constexpr int kTagDone = 2;
constexpr int kTagFailed = 3;
constexpr int kTagReplyBase = 100;
constexpr int kMaxJobs = 10000;  // reply tags up to 100 + 10000 < 32767, MPI's least MPI_TAG_UB
constexpr auto kPollInterval = std::chrono::milliseconds(1);

[[noreturn]] void abort_all(const std::string& message) {
  std::fprintf(stderr, "stemdem: campaign over MPI: %s; aborting all ranks\n", message.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();  // MPI_Abort does not return; for the compiler
}

void send_string(const std::string& text, int dest, int tag) {
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("campaign over MPI: a message of " + std::to_string(text.size()) +
                             " bytes, more than MPI's int count");
  // MPI-3 takes a const buffer.
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string receive_string(const MPI_Status& probed) {
  int count = 0;
  MPI_Get_count(&probed, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

// A reply: its kind, then its text. (Not "W" + text: GCC 12 warns falsely there, -Wrestrict.)
std::string tagged(char kind, const std::string& text) {
  std::string reply(1, kind);
  reply.append(text);
  return reply;
}

std::string what_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

// run_workers, with the slot count checked inside (so a bad `jobs` is a failure of this rank
// like any other, not a throw that would leave the other ranks waiting).
void run_checked_workers(int jobs, const SampleDispatch& dispatch, const SampleRunner& run_one) {
  if (jobs < 1 || jobs > kMaxJobs)
    throw std::invalid_argument("run_samples_mpi: jobs = " + std::to_string(jobs) +
                                ", expected 1 to " + std::to_string(kMaxJobs));
  run_workers(jobs, dispatch, run_one);
}

// ---------------------------------------------------------------------------------------------
// Rank 0: the queue, the records, and the dispatcher loop on the calling thread.
class Coordinator {
 public:
  Coordinator(int size, const std::vector<std::int64_t>& pending,
              const std::function<void(SampleRecord)>& on_record)
      : size_(size), pending_(pending), on_record_(on_record) {}

  void run(int jobs, const SampleRunner& run_one) {
    SampleDispatch local;
    local.next = [this] { return next_local(); };
    local.done = [this](SampleRecord record) { record_local(std::move(record)); };
    // A throw is a failure at once, not when the other local workers are done: remote requests
    // held for the thrown sample's record are answered "A" now.
    const SampleRunner checked_run_one = [&](std::int64_t index) {
      try {
        return run_one(index);
      } catch (...) {
        fail(std::current_exception());
        throw;
      }
    };
    std::atomic<bool> local_finished{false};
    std::thread local_workers;
    try {
      local_workers = std::thread([&] {
        try {
          run_checked_workers(jobs, local, checked_run_one);
        } catch (...) {
          fail(std::current_exception());
        }
        local_finished.store(true);
      });
    } catch (const std::exception& e) {
      abort_all(std::string("rank 0 could not start its workers: ") + e.what());
    }
    try {
      dispatch_until_all_done(local_finished);
    } catch (const std::exception& e) {
      // The loop itself failed (not a sample, not on_record): the other ranks would wait for
      // replies forever, and the local thread may still be running.
      abort_all(std::string("rank 0's dispatcher failed: ") + e.what());
    } catch (...) {
      abort_all("rank 0's dispatcher failed");
    }
    local_workers.join();
    const std::lock_guard lock(mutex_);
    if (first_error_) std::rethrow_exception(first_error_);
    if (recorded_ != pending_.size())
      abort_all("internal error: " + std::to_string(recorded_) + " of " +
                std::to_string(pending_.size()) + " samples recorded at the end");
  }

 private:
  struct Waiting {
    int rank;
    int slot;
  };

  std::optional<std::int64_t> next_local() {
    const std::lock_guard lock(mutex_);
    return take_locked();
  }

  // Hands out the next index (counted as outstanding), or nullopt when there is none or the
  // campaign failed.
  std::optional<std::int64_t> take_locked() {
    if (first_error_ || next_ >= pending_.size()) return std::nullopt;
    ++outstanding_;
    return pending_[next_++];
  }

  void record_local(SampleRecord record) {
    const std::lock_guard lock(mutex_);
    record_locked(std::move(record));
  }

  // on_record, one call at a time (under mutex_); after on_record has thrown it is not called
  // again, but the sample still counts as done.
  void record_locked(SampleRecord record) {
    --outstanding_;
    ++recorded_;
    if (on_record_failed_) return;
    try {
      on_record_(std::move(record));
    } catch (...) {
      on_record_failed_ = true;
      if (!first_error_) first_error_ = std::current_exception();
    }
  }

  void fail(std::exception_ptr error) {
    const std::lock_guard lock(mutex_);
    if (!first_error_) first_error_ = std::move(error);
  }

  void dispatch_until_all_done(const std::atomic<bool>& local_finished) {
    while (!(local_finished.load() && ranks_done_ == size_ - 1)) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        const std::string message = receive_string(status);
        if (status.MPI_TAG == kTagRequest)
          handle_request(status.MPI_SOURCE, message);
        else if (status.MPI_TAG == kTagFailed)
          handle_failed(status.MPI_SOURCE, message);
        else if (status.MPI_TAG == kTagDone)
          handle_done(status.MPI_SOURCE, message);
        else
          throw std::runtime_error("a message with tag " + std::to_string(status.MPI_TAG) +
                                   " from rank " + std::to_string(status.MPI_SOURCE) +
                                   ", expected a request or done");
      }
      release_waiting();
      if (!flag) std::this_thread::sleep_for(kPollInterval);
    }
  }

  void handle_request(int rank, const std::string& message) {
    const auto newline = message.find('\n');
    if (newline == std::string::npos)
      throw std::runtime_error("a request from rank " + std::to_string(rank) + " without its slot");
    const int slot = std::stoi(message.substr(0, newline));
    const std::string line = message.substr(newline + 1);
    std::string reply;
    {
      const std::lock_guard lock(mutex_);
      if (!line.empty()) {
        try {
          record_locked(from_json_line(line));
        } catch (const std::exception& e) {
          // A record that does not parse is a bug of the sender; its sample stays outstanding,
          // which no longer matters once the campaign has failed.
          if (!first_error_)
            first_error_ = std::make_exception_ptr(std::runtime_error(
                "rank " + std::to_string(rank) + " sent a record that does not read back (" +
                e.what() + ")"));
        }
      }
      if (const auto index = take_locked()) {
        reply = tagged('W', std::to_string(*index));
      } else {
        waiting_.push_back({rank, slot});  // answered by release_waiting
        return;
      }
    }
    send_string(reply, rank, kTagReplyBase + slot);
  }

  void handle_failed(int rank, const std::string& message) {
    fail(std::make_exception_ptr(std::runtime_error("rank " + std::to_string(rank) + ": " + message)));
  }

  void handle_done(int rank, const std::string& message) {
    ++ranks_done_;
    if (!message.empty()) handle_failed(rank, message);
  }

  // The held requests, once there is nothing more to wait for: "S" when all samples are
  // recorded, "A" after a failure.
  void release_waiting() {
    if (waiting_.empty()) return;
    std::string reply;
    {
      const std::lock_guard lock(mutex_);
      if (first_error_)
        reply = tagged('A', what_of(first_error_));
      else if (next_ >= pending_.size() && outstanding_ == 0)
        reply = tagged('S', {});
      else
        return;
    }
    for (const auto& w : waiting_) send_string(reply, w.rank, kTagReplyBase + w.slot);
    waiting_.clear();
  }

  const int size_;
  const std::vector<std::int64_t>& pending_;
  const std::function<void(SampleRecord)>& on_record_;
  // Only the dispatcher (the calling thread) touches these two.
  std::deque<Waiting> waiting_;
  int ranks_done_ = 0;
  // Shared with the local workers, under mutex_.
  std::mutex mutex_;
  std::size_t next_ = 0;         // into pending_
  std::size_t outstanding_ = 0;  // handed out, not yet recorded
  std::size_t recorded_ = 0;
  bool on_record_failed_ = false;
  std::exception_ptr first_error_;
};

// ---------------------------------------------------------------------------------------------
// Ranks > 0: each worker thread has a slot (its reply tag) and keeps its finished record until
// its next request.
class Worker {
 public:
  void run(int jobs, const SampleRunner& run_one) {
    // A throw is reported at once: rank 0 may be holding other requests (of this rank's threads
    // too) until the thrown sample's record comes, and this rank's threads are joined only after
    // those requests are answered.
    SampleDispatch remote;
    remote.next = [this] {
      try {
        return next();
      } catch (...) {
        report_failure(std::current_exception());
        throw;
      }
    };
    remote.done = [this](SampleRecord record) {
      try {
        thread_state().pending_line = to_json_line(record);
      } catch (...) {
        report_failure(std::current_exception());
        throw;
      }
    };
    const SampleRunner checked_run_one = [&](std::int64_t index) {
      try {
        return run_one(index);
      } catch (...) {
        report_failure(std::current_exception());
        throw;
      }
    };
    std::exception_ptr error;
    try {
      run_checked_workers(jobs, remote, checked_run_one);
    } catch (...) {
      error = std::current_exception();
    }
    // Every thread has had its last reply: nothing is in flight to this rank any more.
    {
      const std::lock_guard lock(mpi_mutex_);
      send_string(error ? what_of(error) : std::string(), 0, kTagDone);
    }
    if (error) std::rethrow_exception(error);
    if (stopped_) throw std::runtime_error("campaign stopped by a failure: " + stop_reason_);
  }

 private:
  struct ThreadState {
    const Worker* owner = nullptr;
    int slot = 0;
    std::string pending_line;
  };

  ThreadState& thread_state() {
    thread_local ThreadState state;
    if (state.owner != this) state = {this, next_slot_.fetch_add(1), {}};
    return state;
  }

  void report_failure(const std::exception_ptr& error) {
    const std::lock_guard lock(mpi_mutex_);
    if (failure_reported_) return;
    failure_reported_ = true;
    send_string(what_of(error), 0, kTagFailed);
  }

  std::optional<std::int64_t> next() {
    ThreadState& state = thread_state();
    const int tag = kTagReplyBase + state.slot;
    {
      const std::lock_guard lock(mpi_mutex_);
      send_string(std::to_string(state.slot) + "\n" + state.pending_line, 0, kTagRequest);
    }
    state.pending_line.clear();
    std::string reply;
    for (;;) {
      {
        const std::lock_guard lock(mpi_mutex_);
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(0, tag, MPI_COMM_WORLD, &flag, &status);
        if (flag) {
          reply = receive_string(status);
          break;
        }
      }
      std::this_thread::sleep_for(kPollInterval);
    }
    if (!reply.empty() && reply[0] == 'W') return std::stoll(reply.substr(1));
    if (reply == "S") return std::nullopt;
    if (!reply.empty() && reply[0] == 'A') {
      const std::lock_guard lock(mpi_mutex_);
      stopped_ = true;
      stop_reason_ = reply.substr(1);
      return std::nullopt;
    }
    abort_all("rank 0 replied \"" + reply + "\", expected W<index>, S or A<reason>");
  }

  std::mutex mpi_mutex_;  // every MPI call of this rank; also guards stopped_ and stop_reason_
  std::atomic<int> next_slot_{0};
  bool stopped_ = false;
  bool failure_reported_ = false;
  std::string stop_reason_;
};

}  // namespace

bool mpi_built() { return true; }

MpiSession::MpiSession() { init(nullptr, nullptr); }
MpiSession::MpiSession(int& argc, char**& argv) { init(&argc, &argv); }

void MpiSession::init(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) throw std::runtime_error("MPI is already initialised: one MpiSession per process");
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("MPI gives thread level " + std::to_string(provided) +
                             ", expected at least MPI_THREAD_SERIALIZED (" +
                             std::to_string(MPI_THREAD_SERIALIZED) + ")");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();  // MPI_Abort does not return; for the compiler
}

void run_samples_mpi(const MpiSession& session, const std::vector<std::int64_t>& pending, int jobs,
                     const SampleRunner& run_one,
                     const std::function<void(SampleRecord)>& on_record) {
  if (session.rank() == 0) {
    Coordinator(session.size(), pending, on_record).run(jobs, run_one);
  } else {
    Worker().run(jobs, run_one);
  }
}

}  // namespace stemdem

#else  // no MPI in this build

namespace stemdem {
namespace {
[[noreturn]] void no_mpi() {
  throw std::runtime_error(
      "this stemdem was built without MPI (configure with -DSTEMDEM_MPI=ON and an MPI "
      "installation, e.g. libopenmpi-dev)");
}
}  // namespace

bool mpi_built() { return false; }
MpiSession::MpiSession() { no_mpi(); }
MpiSession::MpiSession(int&, char**&) { no_mpi(); }
MpiSession::~MpiSession() = default;
void MpiSession::init(int*, char***) { no_mpi(); }
void MpiSession::abort(int code) const { std::exit(code); }
void run_samples_mpi(const MpiSession&, const std::vector<std::int64_t>&, int, const SampleRunner&,
                     const std::function<void(SampleRecord)>&) {
  no_mpi();
}

}  // namespace stemdem

#endif
