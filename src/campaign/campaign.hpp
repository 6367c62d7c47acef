#pragma once
// Running a campaign (docs/campaigns.md): its pending samples on `jobs` worker threads (or over
// MPI ranks, campaign/mpi.hpp), each finished one recorded in the ledger at once, then the result
// files written. Rerunning into the same folder runs only what the ledger lacks.
#include <csignal>
#include <functional>
#include <string>

#include "campaign/prepare.hpp"
#include "campaign/report.hpp"

namespace stemdem {

class MpiSession;

struct CampaignProgress {
  std::int64_t total = 0;      // samples of this run (the shard's), recorded before included
  std::int64_t done = 0;       // recorded, before or now
  std::int64_t failed = 0;     // of them, not "ok"
  std::int64_t ran_now = 0;    // by this process
  double wall_seconds = 0.0;   // [s] since the start of this process's run
  double seconds_left = 0.0;   // [s] at the rate so far (NaN before the first sample)
};

struct CampaignOptions {
  std::string folder;  // the output folder (a shard's: its own)
  int jobs = 1;        // worker threads (per rank under MPI)
  ShardSelection shard;
  const MpiSession* mpi = nullptr;  // non-null with more than one rank
  // Called after each recorded sample (on rank 0), from one thread at a time.
  std::function<void(const CampaignProgress&)> on_progress;
  // Read between samples (and by the runs): non-zero stops the campaign; what finished is kept.
  const volatile std::sig_atomic_t* stop_requested = nullptr;
};

struct CampaignOutcome {
  CampaignCounts counts;
  std::int64_t already_recorded = 0;  // found in the ledger at the start
  std::int64_t ran_now = 0;
  int dropped_lines = 0;              // the ledger's torn line, cut
  bool interrupted = false;
  bool writes_results = true;         // false on MPI ranks other than 0
};

CampaignOutcome run_campaign(PreparedCampaign& campaign, const CampaignOptions& options);

// Joins the ledgers of the N shards in folder/shard-I-of-N/ into folder/samples.jsonl and writes
// the result files there: the same bytes as the campaign run in one process. InputError when a
// shard is missing, belongs to another campaign, or lacks samples (naming them).
CampaignCounts merge_campaign_shards(const PreparedCampaign& campaign, const std::string& folder);

// "I/N" (the --shard option, the Python API's shard) -> shard I of N; "" -> none. InputError at
// --shard otherwise.
ShardSelection parse_shard(const std::string& text);

// "shard-2-of-8"
std::string shard_folder_name(const ShardSelection& shard);

}  // namespace stemdem
