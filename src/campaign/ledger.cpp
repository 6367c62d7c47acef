// The campaign's ledger of finished samples (campaign/ledger.hpp).
#include "campaign/ledger.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"

namespace stemdem {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw InputError(SourceLocation{path, 0, 0}, "", message);
}

// The file's text; its header checked. Returns the records and the byte length of the whole lines
// that parse (a torn last line is cut there).
struct Loaded {
  std::map<std::int64_t, SampleRecord> records;
  std::size_t good_bytes = 0;
  bool torn = false;
  bool empty = true;
};

Loaded load(const std::string& path, std::uint64_t fingerprint) {
  Loaded out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.empty()) return out;
  out.empty = false;
  std::size_t pos = 0;
  int line_number = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {  // no newline: the write of this line was cut
      out.torn = true;
      break;
    }
    const std::string line = text.substr(pos, end - pos);
    ++line_number;
    if (line_number == 1) {
      std::string got;
      try {
        got = nlohmann::json::parse(line).at("fingerprint").get<std::string>();
      } catch (const std::exception&) {
        fail(path, "is not a campaign's samples.jsonl (its first line is not the campaign header): "
                   "give another --out folder");
      }
      if (got != fmt::format("{:016x}", fingerprint))
        fail(path, fmt::format("holds the samples of another campaign (fingerprint {}, this one {:016x}: "
                               "the campaign file, its base scenario or the stemdem version differ): "
                               "give another --out folder, or delete it to start again", got, fingerprint));
    } else {
      try {
        SampleRecord r = from_json_line(line);
        out.records.emplace(r.index, std::move(r));
      } catch (const std::exception& e) {
        fail(path, fmt::format("line {} is not a sample record ({}); the file was edited or damaged",
                               line_number, e.what()));
      }
    }
    pos = end + 1;
    out.good_bytes = pos;
  }
  return out;
}

void write_all(int fd, const std::string& text, const std::string& path) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd) != 0)
    throw std::runtime_error(fmt::format("cannot flush {}: {}", path, std::strerror(errno)));
}

}  // namespace

Ledger::Ledger(const std::string& folder, const std::string& campaign_name, std::uint64_t fingerprint)
    : path_((std::filesystem::path(folder) / "samples.jsonl").string()) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) fail(folder, fmt::format("cannot create the campaign folder: {}", error.message()));
  Loaded loaded = load(path_, fingerprint);
  if (loaded.torn) {
    dropped_ = 1;
    std::filesystem::resize_file(path_, loaded.good_bytes, error);
    if (error) fail(path_, fmt::format("cannot cut its torn last line: {}", error.message()));
  }
  records_ = std::move(loaded.records);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path_, fmt::format("cannot open for writing: {}", std::strerror(errno)));
  if (loaded.empty || loaded.good_bytes == 0) write_all(fd_, header_line(campaign_name, fingerprint) + "\n", path_);
}

std::string Ledger::header_line(const std::string& name, std::uint64_t fingerprint) {
  nlohmann::ordered_json j;
  j["stemdem_campaign"] = name;
  j["fingerprint"] = fmt::format("{:016x}", fingerprint);
  return j.dump();
}

Ledger::~Ledger() {
  if (fd_ >= 0) ::close(fd_);
}

void Ledger::append(const SampleRecord& record) {
  const std::string line = to_json_line(record) + "\n";
  const std::lock_guard<std::mutex> lock(mutex_);
  write_all(fd_, line, path_);
  records_.emplace(record.index, record);
}

std::map<std::int64_t, SampleRecord> Ledger::read(const std::string& path, std::uint64_t fingerprint) {
  if (!std::filesystem::exists(path)) fail(path, "no such file: this shard has not run");
  return load(path, fingerprint).records;
}

}  // namespace stemdem
