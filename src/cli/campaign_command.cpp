// `stemdem campaign`: runs a campaign on this machine's cores, over MPI ranks when started by
// mpirun (and built with MPI), or one shard of it; `stemdem campaign merge` joins the shards.
#include "cli/campaign_command.hpp"

#include <fmt/format.h>
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "campaign/campaign.hpp"
#include "campaign/mpi.hpp"
#include "campaign/parse.hpp"
#include "cli/common.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {
namespace {

// mpirun (OpenMPI, MPICH, srun with PMI) sets these in each process it starts.
bool started_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

// One line per word output: the probability of each class over all samples.
void print_classes(const std::string& folder) {
  std::ifstream in(std::filesystem::path(folder) / "campaign.json");
  const auto j = nlohmann::ordered_json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("classes")) return;
  for (const auto& [output, table] : j["classes"].items()) {
    std::string line;
    for (const auto& [cls, v] : table["classes"].items()) {
      if (v["p"].is_null()) continue;
      line += fmt::format("{}{} {:.3g} [{:.3g}, {:.3g}]", line.empty() ? "" : ", ", cls,
                          v["p"].get<double>(), v["low"].get<double>(), v["high"].get<double>());
    }
    fmt::print("  {} (of {} samples, Wilson 95 %): {}\n", output, table["n"].get<long>(), line);
  }
}

std::function<void(const CampaignProgress&)> progress_printer(bool quiet) {
  if (quiet) return {};
  auto status = std::make_shared<StatusLine>(0.5, 5.0);
  return [status](const CampaignProgress& p) {
    const bool end = p.done == p.total;
    const double rate = p.wall_seconds > 0 ? static_cast<double>(p.ran_now) / p.wall_seconds : 0.0;
    status->show(p.wall_seconds,
                 fmt::format("campaign: {}/{} samples done ({} failed), {:.3g} samples/min, {} "
                             "elapsed, about {} left",
                             p.done, p.total, p.failed, 60.0 * rate,
                             format_duration(p.wall_seconds), format_duration(p.seconds_left)),
                 end);
    if (end) status->end();
  };
}

int run_command(const CampaignCommand& cmd, const MpiSession* mpi) {
  const bool root = mpi == nullptr || mpi->rank() == 0;
  const std::string text = toml_reader::read_text_file(cmd.file, "campaign file", "a TOML file",
                                                       SourceLocation{cmd.file, 0, 0});
  auto prepared = prepare_campaign(parse_campaign(text, cmd.file), text);
  PreparedCampaign& c = *prepared;
  const ShardSelection shard = parse_shard(cmd.shard);
  const std::string base = cmd.out_dir.empty() ? "out/" + c.spec.name : cmd.out_dir;

  if (cmd.merge) {
    if (shard.active()) throw InputError({}, "--shard", "merge joins all the shards: give no --shard");
    const CampaignCounts counts = merge_campaign_shards(c, base);
    if (!cmd.quiet) {
      fmt::print("stemdem {}: campaign {}: merged {} samples ({} ok, {} failed) into {}/: results.csv, "
                 "campaign.json, timings.csv, samples.jsonl\n",
                 kVersion, c.spec.name, counts.recorded, counts.ok, counts.failed, base);
      print_classes(base);
    }
    return kExitOk;
  }

  CampaignOptions options;
  options.folder = shard.active() ? (std::filesystem::path(base) / shard_folder_name(shard)).string() : base;
  options.shard = shard;
  options.mpi = mpi;
  options.jobs = cmd.jobs > 0 ? cmd.jobs
                 : mpi != nullptr ? 1
                                  : available_cores();
  options.stop_requested = &g_stop_signal;
  if (root) options.on_progress = progress_printer(cmd.quiet);
  install_stop_handlers();
  if (root && !cmd.quiet) {
    const std::int64_t total = shard.active() ? (c.spec.samples - shard.index + shard.count) / shard.count
                                              : c.spec.samples;
    fmt::print("stemdem {}: campaign {}: {} sample(s){} of {}, {} worker(s){}; writing to {}/\n", kVersion,
               c.spec.name, total, shard.active() ? fmt::format(" (shard {}/{})", shard.index, shard.count) : "",
               c.spec.scenario, options.jobs,
               mpi != nullptr ? fmt::format(" on each of {} MPI ranks", mpi->size()) : "", options.folder);
    std::fflush(stdout);
  }
  const CampaignOutcome outcome = run_campaign(c, options);
  if (!root) return outcome.interrupted ? 128 + static_cast<int>(g_stop_signal) : kExitOk;
  if (outcome.dropped_lines > 0)
    fmt::print(stderr, "warning: {}/samples.jsonl ended in a torn line (a run was killed while writing "
                       "it): dropped; that sample ran again\n", options.folder);
  if (!cmd.quiet) {
    fmt::print("  {} sample(s) recorded before, {} run now; {} of {} recorded, {} ok, {} failed\n",
               outcome.already_recorded, outcome.ran_now, outcome.counts.recorded, outcome.counts.samples,
               outcome.counts.ok, outcome.counts.failed);
    print_classes(options.folder);
    fmt::print("  wrote in {}/: results.csv, campaign.json, timings.csv, samples.jsonl{}\n", options.folder,
               shard.active() ? fmt::format(" (merge the shards: stemdem campaign merge {} --out {})",
                                            cmd.file, base)
                              : "");
  }
  if (outcome.counts.failed > 0)
    fmt::print(stderr, "warning: {} sample(s) failed: see the status and error columns of {}/results.csv\n",
               outcome.counts.failed, options.folder);
  if (outcome.interrupted) {
    fmt::print(stderr, "stopped: {} of {} samples recorded; run the same command again to run the rest\n",
               outcome.counts.recorded, outcome.counts.samples);
    return 128 + (g_stop_signal != 0 ? static_cast<int>(g_stop_signal) : SIGINT);
  }
  return kExitOk;
}

}  // namespace

int command_campaign(const CampaignCommand& cmd) {
  if (!(mpi_built() && started_by_mpirun())) return run_command(cmd, nullptr);
  const MpiSession session;
  if (session.size() == 1) return run_command(cmd, nullptr);
  try {
    return run_command(cmd, &session);
  } catch (const std::exception& e) {
    // The other ranks may be waiting for this one: say why, then end them all.
    fmt::print(stderr, "error (MPI rank {}): {}\n", session.rank(), e.what());
    std::fflush(stderr);
    session.abort(dynamic_cast<const InputError*>(&e) != nullptr ? kExitBadInput : kExitFailure);
  }
  return kExitFailure;
}

}  // namespace stemdem
