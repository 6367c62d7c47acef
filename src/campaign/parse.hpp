#pragma once
// Campaign file (TOML) -> CampaignSpec: every key checked as the scenario's are (unknown keys with
// the nearest suggested, types, ranges, keys across entries), with file, line and key in each
// error. What needs the base scenario (the paths exist, the values fit its keys, the outputs name
// its stems and bodies) is checked by prepare_campaign (campaign/prepare.hpp).
#include <string>
#include <string_view>

#include "campaign/spec.hpp"

namespace stemdem {

CampaignSpec parse_campaign(std::string_view toml_text, const std::string& file_name);
CampaignSpec parse_campaign_file(const std::string& path);

}  // namespace stemdem
