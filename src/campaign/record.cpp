// SampleRecord <-> one line of JSON (nlohmann::json: numbers in shortest round-trip form).
#include "campaign/record.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/names.hpp"

namespace stemdem {
namespace {

constexpr std::array<NamedValue<SampleStatus>, 5> kStatusNames{{
    {SampleStatus::Ok, "ok"},
    {SampleStatus::InputError, "input_error"},
    {SampleStatus::SimulationError, "simulation_error"},
    {SampleStatus::Error, "error"},
    {SampleStatus::Interrupted, "interrupted"},
}};

// JSON has no NaN or infinity: they are written as the strings "nan", "inf", "-inf", and a word
// value as {"s": word}, so that the two never mix.
nlohmann::json value_json(const CampaignValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return nlohmann::json{{"s", *s}};
  const double x = std::get<double>(v);
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

CampaignValue json_value(const nlohmann::json& j) {
  if (j.is_object()) return j.at("s").get<std::string>();
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return HUGE_VAL;
    if (s == "-inf") return -HUGE_VAL;
    throw std::runtime_error("not a sample value: \"" + s + "\"");
  }
  return j.get<double>();
}

nlohmann::json values_json(const std::vector<CampaignValue>& values) {
  auto a = nlohmann::json::array();
  for (const auto& v : values) a.push_back(value_json(v));
  return a;
}

std::vector<CampaignValue> json_values(const nlohmann::json& a) {
  std::vector<CampaignValue> out;
  for (const auto& j : a) out.push_back(json_value(j));
  return out;
}

}  // namespace

std::string_view status_name(SampleStatus status) { return name_of(kStatusNames, status); }

std::string to_json_line(const SampleRecord& r) {
  nlohmann::ordered_json j;
  j["index"] = r.index;
  j["seed"] = r.seed;
  j["status"] = status_name(r.status);
  j["error"] = r.error;
  j["inputs"] = values_json(r.inputs);
  j["outputs"] = values_json(r.outputs);
  j["wall_seconds"] = r.wall_seconds;
  j["worker"] = r.worker;
  return j.dump();
}

SampleRecord from_json_line(const std::string& line) {
  try {
    const auto j = nlohmann::json::parse(line);
    SampleRecord r;
    r.index = j.at("index").get<std::int64_t>();
    r.seed = j.at("seed").get<std::uint64_t>();
    const auto status = j.at("status").get<std::string>();
    const auto found = value_of(kStatusNames, status);
    if (!found) throw std::runtime_error("unknown status \"" + status + "\"");
    r.status = *found;
    r.error = j.at("error").get<std::string>();
    r.inputs = json_values(j.at("inputs"));
    r.outputs = json_values(j.at("outputs"));
    r.wall_seconds = j.at("wall_seconds").get<double>();
    r.worker = j.at("worker").get<std::string>();
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("not a sample record: ") + e.what());
  }
}

}  // namespace stemdem
