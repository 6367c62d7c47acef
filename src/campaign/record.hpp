#pragma once
// One finished sample of a campaign, as the ledger (campaign/ledger.hpp) keeps it: one line of
// JSON per sample, the unit that workers, MPI ranks and shards hand over.
#include <cstdint>
#include <string>
#include <vector>

#include "campaign/spec.hpp"

namespace stemdem {

// Interrupted: stopped by a signal before its end; handed back but never recorded (it runs again
// when the campaign is rerun).
enum class SampleStatus { Ok, InputError, SimulationError, Error, Interrupted };

struct SampleRecord {
  std::int64_t index = 0;
  std::uint64_t seed = 0;
  SampleStatus status = SampleStatus::Ok;
  std::string error;                    // the message when status != Ok
  std::vector<CampaignValue> inputs;    // campaign.inputs order
  std::vector<CampaignValue> outputs;   // campaign.outputs order (NaN / "" when status != Ok)
  double wall_seconds = 0.0;            // [s] compile and run (timings.csv, not results.csv)
  std::string worker;                   // "host/pid/thread" (timings.csv)
};

std::string_view status_name(SampleStatus status);

// One line of JSON (no newline) and back; the inverse gives the same record bit for bit
// (numbers in shortest round-trip form). from_json_line throws std::runtime_error on a line
// that is not a whole record.
std::string to_json_line(const SampleRecord& record);
SampleRecord from_json_line(const std::string& line);

}  // namespace stemdem
