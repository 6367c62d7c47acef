#pragma once
// `stemdem campaign FILE` and `stemdem campaign merge FILE` (docs/campaigns.md).
#include <string>

namespace stemdem {

struct CampaignCommand {
  std::string file;
  std::string out_dir;  // "" : out/<campaign name>
  int jobs = 0;         // 0: all cores (1 per rank under MPI)
  std::string shard;    // "I/N" or ""
  bool merge = false;
  bool quiet = false;
};

int command_campaign(const CampaignCommand& command);

}  // namespace stemdem
