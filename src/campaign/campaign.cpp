// Running and merging campaigns (campaign/campaign.hpp).
#include "campaign/campaign.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <regex>

#include "campaign/execute.hpp"
#include "campaign/ledger.hpp"
#include "campaign/mpi.hpp"
#include "core/error.hpp"
#include "io/csv.hpp"

namespace stemdem {

ShardSelection parse_shard(const std::string& text) {
  ShardSelection s;
  if (text.empty()) return s;
  int i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 1 || i > n)
    throw InputError({}, "--shard", fmt::format("got '{}', expected I/N with 1 <= I <= N (shard I of N: "
                                                "the samples whose index mod N is I - 1)", text));
  s.index = i;
  s.count = n;
  return s;
}

std::string shard_folder_name(const ShardSelection& shard) {
  return fmt::format("shard-{}-of-{}", shard.index, shard.count);
}

CampaignOutcome run_campaign(PreparedCampaign& c, const CampaignOptions& options) {
  c.stop_requested = options.stop_requested;
  const bool mpi = options.mpi != nullptr && options.mpi->size() > 1;
  const bool root = !mpi || options.mpi->rank() == 0;
  CampaignOutcome outcome;
  outcome.writes_results = root;

  std::unique_ptr<Ledger> ledger;
  std::vector<std::int64_t> pending;
  CampaignProgress progress;
  if (root) {
    ledger = std::make_unique<Ledger>(options.folder, c.spec.name, c.fingerprint);
    outcome.dropped_lines = ledger->dropped_lines();
    for (std::int64_t i = 0; i < c.spec.samples; ++i) {
      if (!options.shard.holds(i)) continue;
      ++progress.total;
      if (ledger->has(i)) {
        ++outcome.already_recorded;
        if (ledger->records().at(i).status != SampleStatus::Ok) ++progress.failed;
      } else {
        pending.push_back(i);
      }
    }
    progress.done = outcome.already_recorded;
  }

  const auto start = std::chrono::steady_clock::now();
  std::mutex progress_mutex;
  bool interrupted = false;
  // On rank 0 (or the one process): keeps a finished sample and reports progress.
  const auto record = [&](SampleRecord r) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    if (r.status == SampleStatus::Interrupted) {
      interrupted = true;
      return;
    }
    ledger->append(r);
    ++progress.done;
    ++progress.ran_now;
    if (r.status != SampleStatus::Ok) ++progress.failed;
    progress.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = progress.ran_now / progress.wall_seconds;
    progress.seconds_left = rate > 0.0 ? (progress.total - progress.done) / rate
                                       : std::numeric_limits<double>::quiet_NaN();
    if (options.on_progress) options.on_progress(progress);
  };
  // Once stopped, a sample handed out is handed back at once (MPI's rank 0 goes on handing out
  // what is pending: each comes back interrupted, unrecorded).
  const SampleRunner run_one = [&](std::int64_t i) {
    if (options.stop_requested != nullptr && *options.stop_requested != 0) {
      SampleRecord r;
      r.index = i;
      r.status = SampleStatus::Interrupted;
      return r;
    }
    return run_sample(c, i);
  };

  if (mpi) {
    run_samples_mpi(*options.mpi, pending, options.jobs, run_one, record);
  } else {
    std::mutex next_mutex;
    std::size_t next = 0;
    SampleDispatch dispatch;
    dispatch.next = [&]() -> std::optional<std::int64_t> {
      const std::lock_guard<std::mutex> lock(next_mutex);
      if (next >= pending.size()) return std::nullopt;
      if (options.stop_requested != nullptr && *options.stop_requested != 0) return std::nullopt;
      return pending[next++];
    };
    dispatch.done = record;
    run_workers(std::max(1, options.jobs), dispatch, run_one);
  }

  if (!root) return outcome;
  outcome.ran_now = progress.ran_now;
  outcome.interrupted = interrupted || (options.stop_requested != nullptr && *options.stop_requested != 0);
  outcome.counts = write_campaign_results(options.folder, c, ledger->records(), options.shard);
  return outcome;
}

CampaignCounts merge_campaign_shards(const PreparedCampaign& c, const std::string& folder) {
  namespace fs = std::filesystem;
  const std::regex pattern(R"(shard-(\d+)-of-(\d+))");
  int count = 0;
  std::vector<int> found;
  std::error_code error;
  if (!fs::is_directory(folder, error))
    throw InputError(SourceLocation{folder, 0, 0}, "",
                     "no such folder: expected the campaign folder holding the shards' folders shard-I-of-N");
  for (const auto& entry : fs::directory_iterator(folder)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || !std::regex_match(name, m, pattern)) continue;
    const int n = std::stoi(m[2]);
    if (count != 0 && n != count)
      throw InputError(SourceLocation{folder, 0, 0}, "",
                       fmt::format("holds shards of {} and of {} parts: expected the shards of one --shard I/N", count, n));
    count = n;
    found.push_back(std::stoi(m[1]));
  }
  if (count == 0)
    throw InputError(SourceLocation{folder, 0, 0}, "",
                     "holds no shard folders (shard-I-of-N): run the campaign with --shard I/N and the same --out first");
  std::map<std::int64_t, SampleRecord> records;
  std::vector<std::string> incomplete;
  for (int i = 1; i <= count; ++i) {
    const ShardSelection shard{i, count};
    const std::string path = (fs::path(folder) / shard_folder_name(shard) / "samples.jsonl").string();
    if (std::find(found.begin(), found.end(), i) == found.end()) {
      incomplete.push_back(fmt::format("{}/{} (not run)", i, count));
      continue;
    }
    auto part = Ledger::read(path, c.fingerprint);
    std::int64_t missing = 0;
    for (std::int64_t k = i - 1; k < c.spec.samples; k += count)
      if (!part.count(k)) ++missing;
    if (missing > 0) incomplete.push_back(fmt::format("{}/{} ({} sample(s) missing)", i, count, missing));
    for (auto& [k, r] : part)
      if (shard.holds(k)) records.emplace(k, std::move(r));
  }
  if (!incomplete.empty())
    throw InputError(SourceLocation{folder, 0, 0}, "",
                     fmt::format("cannot merge: shard(s) {} incomplete; rerun them with the same "
                                 "command (they resume)", fmt::join(incomplete, ", ")));
  std::string text = Ledger::header_line(c.spec.name, c.fingerprint) + "\n";
  for (const auto& [k, r] : records) text += to_json_line(r) + "\n";
  write_file_atomically((fs::path(folder) / "samples.jsonl").string(), text);
  return write_campaign_results(folder, c, records, ShardSelection{});
}

}  // namespace stemdem
