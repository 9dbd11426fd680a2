#include "printer/journal.h"

#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace rolypoly::printer {

JournalWriter::~JournalWriter() {
  if (file_) std::fclose(file_);
}

Status JournalWriter::open(const std::string& path, const std::string& job_path,
                           std::int64_t commands) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) return make_error(ErrorCode::kIo, fmt::format("cannot write the journal {}", path));
  fmt::print(file_, "rolypoly-journal 1\njob {} {}\n", job_path, commands);
  std::fflush(file_);
  return ok_status();
}

void JournalWriter::ack(std::int64_t acknowledged, int layer, double z_mm) {
  if (!file_) return;
  fmt::print(file_, "ack {} {} {:.3f}\n", acknowledged, layer, z_mm);
  std::fflush(file_);
}

void JournalWriter::end(const std::string& outcome, const std::string& message) {
  if (!file_) return;
  fmt::print(file_, "end {} {}\n", outcome, message);
  std::fflush(file_);
}

Result<JournalRecord> read_journal(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kIo, fmt::format("cannot read the journal {}", path));
  std::string line;
  if (!std::getline(in, line) || line != "rolypoly-journal 1") {
    return make_error(ErrorCode::kParse, fmt::format("{} is not a rolypoly journal", path));
  }
  JournalRecord r;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    ss.imbue(std::locale::classic());
    std::string tag;
    ss >> tag;
    if (tag == "job") {
      // The path may hold spaces: the count is the last word.
      const std::size_t last = line.rfind(' ');
      if (last == std::string::npos || last < 4) continue;
      r.job_path = line.substr(4, last - 4);
      r.commands = std::atoll(line.c_str() + last + 1);
    } else if (tag == "ack") {
      JournalRecord next = r;
      if (ss >> next.acknowledged >> next.layer >> next.z_mm)
        r = next;  // a torn last line is skipped
    } else if (tag == "end") {
      ss >> r.outcome;
    }
  }
  return r;
}

}  // namespace rolypoly::printer
