// The Marlin model's serial side: receive buffer, emergency parser, line checks in Marlin's
// order, replies with latency and faults. Command execution is in marlin_model_commands.cpp.
#include <algorithm>
#include <charconv>
#include <optional>

#include <fmt/format.h>

#include "printer/gcode_line.h"
#include "printer/marlin_model.h"

namespace rolypoly::printer {
namespace {

// A different printable byte that keeps the corruption detectable by the XOR checksum:
// never a line end, '*', ';', '(' or 'N'.
char mutate(char c, std::mt19937& rng) {
  for (;;) {
    const char r = static_cast<char>('!' + rng() % 90);
    if (r != c && r != '*' && r != ';' && r != '(' && r != 'N') return r;
  }
}

}  // namespace

MarlinModel::MarlinModel(const EmulatorConfig& config)
    : config_(config),
      rng_(config.seed),
      reset_after_(config.faults.reset_after),
      disconnect_after_(config.faults.disconnect_after),
      reenumerate_after_(config.faults.reenumerate_after),
      fatal_after_(config.faults.fatal_after) {
  if (config_.banner_at_start) reboot(0);
}

bool MarlinModel::chance(double p) {
  return p > 0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

std::string MarlinModel::temperatures() const {
  return fmt::format("T:{:.1f} /{:.1f} B:{:.1f} /{:.1f} @:0 B@:0", hotend_, hotend_target_, bed_,
                     bed_target_);
}

void MarlinModel::send(std::string s, double now) {
  if (s.size() > 1 && chance(config_.faults.corrupt_to_host)) {
    s[rng_() % (s.size() - 1)] = static_cast<char>(0x80 | (rng_() & 0x7f));
    ++counts_.corrupt_to_host;
  }
  delayed_.emplace_back(now + config_.reply_latency_ms, std::move(s));
}

void MarlinModel::send_ok(double now) {
  if (chance(config_.faults.lose_ok)) {
    ++counts_.lost_oks;
    return;
  }
  const int free_slots = config_.command_buffer - static_cast<int>(queue_.size());
  send(config_.advanced_ok ? fmt::format("ok N{} P15 B{}\n", last_n_, free_slots)
                           : std::string("ok\n"),
       now);
}

void MarlinModel::request_resend(const char* why, double now) {
  // Marlin empties its receive buffer: lines sent ahead vanish.
  rx_ring_.clear();
  line_buf_.clear();
  ++counts_.errors_sent;
  send(fmt::format("Error:{}, Last Line: {}\n", why, last_n_), now);
  send(fmt::format("Resend: {}\n", last_n_ + 1), now);
  if (config_.ok_after_resend) send("ok\n", now);
}

void MarlinModel::kill(double now) {
  killed_ = true;
  send("Error:Printer halted. kill() called!\n", now);
}

void MarlinModel::reboot(double now) {
  queue_.clear();
  rx_ring_.clear();
  line_buf_.clear();
  ep_line_.clear();
  last_n_ = 0;
  executing_ = killed_ = heating_ = waiting_for_user_ = false;
  saving_ = sd_printing_ = false;
  sd_selected_.clear();
  sd_pos_ = 0;
  autoreport_ms_ = 0;
  hotend_ = bed_ = 20;
  hotend_target_ = bed_target_ = 0;
  send("start\n", now);
  send("echo: External Reset\n", now);
  send(fmt::format("echo:{}\n", config_.firmware_name), now);
  send("echo:SD card ok\n", now);
}

void MarlinModel::put_sd_file(const std::string& name, std::string content) {
  std::string upper = name;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  sd_files_[upper] = std::move(content);
}

void MarlinModel::emergency_parse(char c, double now) {
  // Marlin's emergency parser reads the bytes as they arrive, before the receive buffer,
  // so it acts even when the queue is blocked (a pause waiting for M876) or the buffer full.
  if (c != '\n' && c != '\r') {
    if (ep_line_.size() < 200) ep_line_.push_back(c);
    return;
  }
  const std::string line = std::move(ep_line_);
  ep_line_.clear();
  if (line.find("M112") != std::string::npos) {
    if (!killed_) {
      executed_.push_back("M112");
      kill(now);
    }
    return;
  }
  if (waiting_for_user_ &&
      (line.find("M876 S") != std::string::npos || line.find("M108") != std::string::npos)) {
    end_pause(now);
  }
}

void MarlinModel::receive(std::string_view bytes, double now) {
  for (char c : bytes) {
    emergency_parse(c, now);
    if (static_cast<int>(rx_ring_.size()) < config_.rx_buffer_bytes) {
      rx_ring_.push_back(c);
    } else {
      ++counts_.rx_overflow_bytes;
    }
    drain(now);
  }
}

void MarlinModel::drain(double now) {
  while (static_cast<int>(queue_.size()) < config_.command_buffer && !rx_ring_.empty() &&
         !disconnected_) {
    const char c = rx_ring_.front();
    rx_ring_.erase(0, 1);
    if (c == '\n' || c == '\r') {
      std::string line;
      line.swap(line_buf_);
      process_line(std::move(line), now);
    } else if (line_buf_.size() < 200) {
      line_buf_.push_back(c);
    }
  }
}

void MarlinModel::process_line(std::string line, double now) {
  const EmulatorFaults& f = config_.faults;
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  std::size_t start = 0;
  while (start < line.size() && line[start] == ' ') ++start;
  line.erase(0, start);
  if (line.empty() || killed_) return;
  const std::size_t star = line.rfind('*');
  if (line[0] == 'N' && star != std::string::npos && star > 1 && chance(f.corrupt_to_printer)) {
    const std::size_t pos = 1 + rng_() % (star - 1);
    line[pos] = mutate(line[pos], rng_);
    ++counts_.corrupt_to_printer;
  }
  if (line[0] != 'N') {
    if (star != std::string::npos) {
      request_resend("No Line Number with checksum", now);  // Prusa's check
      return;
    }
    // Unnumbered lines are taken unchecked, except while writing to the SD card.
    if (saving_ && command_word(line) != "M29") {
      request_resend("No Checksum with line number", now);
      return;
    }
    queue_.push_back({line, false});
    return;
  }
  long n = 0;
  std::size_t i = 1;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') n = n * 10 + (line[i++] - '0');
  const std::size_t m110 = line.find("M110");
  // Marlin's order: the line number first, then the checksum.
  if (m110 == std::string::npos && n != last_n_ + 1) {
    if (config_.drop_repeats && (n == last_n_ || n == last_n_ - 1)) {
      ++counts_.duplicates_dropped;
      return;
    }
    request_resend("Line Number is not Last Line Number+1", now);
    return;
  }
  if (star == std::string::npos) {
    request_resend("No Checksum with line number", now);
    return;
  }
  int given = -1;
  const std::string cs_text = line.substr(star + 1);
  auto [p, ec] = std::from_chars(cs_text.data(), cs_text.data() + cs_text.size(), given);
  if (ec != std::errc() || p != cs_text.data() + cs_text.size() ||
      given != checksum(std::string_view(line).substr(0, star))) {
    request_resend("checksum mismatch", now);
    return;
  }
  if (chance(f.resend_storm)) {
    ++counts_.storms;
    request_resend("checksum mismatch", now);
    const int echoes = 1 + static_cast<int>(rng_() % 3);
    for (int k = 0; k < echoes; ++k) request_resend("Line Number is not Last Line Number+1", now);
    return;
  }
  while (i < line.size() && line[i] == ' ') ++i;
  std::string body = line.substr(i, star - i);
  while (!body.empty() && body.back() == ' ') body.pop_back();
  last_n_ = n;
  if (m110 != std::string::npos) {
    // M110 N<x> sets the number; Marlin finds it anywhere in the line.
    const std::size_t arg = line.find(" N", m110);
    if (arg != std::string::npos && arg < star) {
      long v = 0;
      std::from_chars(line.data() + arg + 2, line.data() + star, v);
      last_n_ = v;
    }
  } else if (chance(f.numbering_ahead)) {
    // The firmware counts lines it never got: every line the host sends next is refused.
    ++counts_.numbering_ahead;
    last_n_ += 100 + static_cast<long>(rng_() % 100);
  }
  if (saving_ && command_word(body) != "M29") {
    // M28: the line goes to the file, as Marlin writes it (CardReader::write_command).
    sd_files_[saving_name_] += body + "\r\n";
    send_ok(now);
    return;
  }
  queue_.push_back({std::move(body), false});
}

bool MarlinModel::step(double now) {
  if (disconnected_) return false;
  bool progressed = false;
  for (bool again = true; again && !disconnected_;) {
    again = false;
    drain(now);
    if (killed_) break;
    if (sd_printing_ && !waiting_for_user_ &&
        static_cast<int>(queue_.size()) < config_.command_buffer) {
      feed_sd_line(now);
    }
    if (waiting_for_user_) {
      // Marlin's keepalive while a person is awaited.
      if (now >= next_busy_) {
        next_busy_ = now + config_.busy_interval_ms;
        send("echo:busy: paused for user\n", now);
      }
      break;
    }
    if (queue_.empty()) break;
    if (!executing_) {
      executing_ = true;
      exec_end_ =
          now + config_.command_time_ms + (queue_.front().from_sd ? config_.sd_line_time_ms : 0.0);
      const std::string word = command_word(queue_.front().command);
      heating_ = (word == "M109" || word == "M190") && config_.heat_time_ms > 0;
      if (heating_) {
        exec_end_ += config_.heat_time_ms;
        next_report_ = now;
      }
      if (chance(config_.faults.busy)) {
        ++counts_.busy;
        exec_end_ += config_.faults.busy_ms;
        send("echo:busy: processing\n", now);
      }
    }
    if (heating_ && now >= next_report_ && now < exec_end_) {
      next_report_ = now + std::min(1000.0, config_.heat_time_ms / 3.0 + 1);
      send(fmt::format("{} W:?\n", temperatures()), now);
    }
    if (now >= exec_end_) {
      const Queued q = queue_.front();
      queue_.pop_front();
      executing_ = false;
      finish(q.command, q.from_sd, now);
      one_shot_faults(now);
      progressed = again = true;
    }
  }
  if (autoreport_ms_ > 0 && now >= next_autoreport_ && !killed_) {
    next_autoreport_ = now + autoreport_ms_;
    send(fmt::format(" {}\n", temperatures()), now);
  }
  return progressed;
}

std::string MarlinModel::take_output(double now) {
  std::string out;
  while (!delayed_.empty() && delayed_.front().first <= now) {
    out += delayed_.front().second;
    delayed_.pop_front();
  }
  return out;
}

}  // namespace rolypoly::printer
