#pragma once
// The journal of acknowledged lines: a small append-only text file written while a job runs,
// so that a job interrupted by a host crash, a reset or an unplugged cable can be resumed
// from a chosen layer. Format, one record a line:
//   rolypoly-journal 1
//   job <path> <commands>
//   ack <commands acknowledged> <layer> <z_mm>
//   end <done|cancelled|failed> <message>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include "core/result.h"

namespace rolypoly::printer {

class JournalWriter {
 public:
  JournalWriter() = default;
  ~JournalWriter();
  Status open(const std::string& path, const std::string& job_path, std::int64_t commands);
  void ack(std::int64_t acknowledged, int layer, double z_mm);
  void end(const std::string& outcome, const std::string& message);

 private:
  std::FILE* file_ = nullptr;
};

struct JournalRecord {
  std::string job_path;
  std::int64_t commands = 0;
  std::int64_t acknowledged = 0;
  int layer = 0;
  double z_mm = 0;
  std::string outcome;  // empty: the host stopped without writing an end (crash)
};

Result<JournalRecord> read_journal(const std::string& path);

}  // namespace rolypoly::printer
