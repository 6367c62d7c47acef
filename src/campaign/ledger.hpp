#pragma once
// The record of a campaign's finished samples: FOLDER/samples.jsonl, a header line then one line
// of JSON per sample (campaign/record.hpp), appended with one write and flushed to disk
// (fdatasync) before the next sample is handed out. A kill leaves at worst a torn last line,
// which opening drops; rerunning the campaign then runs only the samples that are not in it.
// The header holds the campaign's fingerprint: a folder of another campaign is refused.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "campaign/record.hpp"

namespace stemdem {

class Ledger {
 public:
  // Opens FOLDER/samples.jsonl, creating the folder and the file when missing; loads its records.
  // InputError naming the file when it belongs to another campaign or cannot be read or written.
  Ledger(const std::string& folder, const std::string& campaign_name, std::uint64_t fingerprint);
  ~Ledger();
  Ledger(const Ledger&) = delete;
  Ledger& operator=(const Ledger&) = delete;

  const std::string& path() const { return path_; }
  // By index; a sample recorded twice (two shards' ledgers merged by hand) keeps its first record.
  const std::map<std::int64_t, SampleRecord>& records() const { return records_; }
  bool has(std::int64_t index) const { return records_.count(index) != 0; }
  // Thread-safe: appends the line, flushes it to disk, then adds it to records().
  void append(const SampleRecord& record);
  // How many torn lines opening dropped (0 or 1).
  int dropped_lines() const { return dropped_; }

  // The first line of a ledger (no newline).
  static std::string header_line(const std::string& campaign_name, std::uint64_t fingerprint);
  // Reads the records of a ledger without opening it for writing (merge); InputError when the
  // fingerprint differs from `fingerprint` or the file cannot be read.
  static std::map<std::int64_t, SampleRecord> read(const std::string& path, std::uint64_t fingerprint);

 private:
  std::string path_;
  int fd_ = -1;
  int dropped_ = 0;
  std::map<std::int64_t, SampleRecord> records_;
  std::mutex mutex_;
};

}  // namespace stemdem
