// The Marlin model's commands: what each answers, pauses and prompts, the SD card, and the
// one-shot faults that fire after a number of executed commands.
#include <algorithm>
#include <charconv>
#include <optional>

#include <fmt/format.h>

#include "printer/gcode_line.h"
#include "printer/marlin_model.h"

namespace rolypoly::printer {
namespace {

std::optional<double> word_value(const std::string& command, char letter) {
  for (std::size_t i = 0; i + 1 < command.size(); ++i) {
    if (command[i] == letter && (i == 0 || command[i - 1] == ' ')) {
      double v = 0;
      auto [p, ec] = std::from_chars(command.data() + i + 1, command.data() + command.size(), v);
      if (ec == std::errc()) return v;
    }
  }
  return std::nullopt;
}

// "M23 toy.gco" → "TOY.GCO": the argument, upper case, without a leading '/'.
std::string file_argument(const std::string& command) {
  std::size_t i = command.find(' ');
  if (i == std::string::npos) return {};
  while (i < command.size() && command[i] == ' ') ++i;
  if (i < command.size() && command[i] == '/') ++i;
  std::string name = command.substr(i);
  while (!name.empty() && name.back() == ' ') name.pop_back();
  for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

}  // namespace

void MarlinModel::move(const std::string& word, const std::string& command) {
  if (word == "G92") {
    if (auto v = word_value(command, 'X')) x_ = *v;
    if (auto v = word_value(command, 'Y')) y_ = *v;
    if (auto v = word_value(command, 'Z')) z_ = *v;
    if (auto v = word_value(command, 'E')) e_ = *v;
    return;
  }
  if (auto v = word_value(command, 'X')) x_ = *v;
  if (auto v = word_value(command, 'Y')) y_ = *v;
  if (auto v = word_value(command, 'Z')) z_ = *v;
  if (auto v = word_value(command, 'E')) e_ = *v;
}

void MarlinModel::start_pause(const std::string& word, bool from_sd, double now) {
  ++counts_.prompts;
  waiting_for_user_ = true;
  pause_from_sd_ = from_sd;
  pause_word_ = word;
  next_busy_ = now + config_.busy_interval_ms;
  // Marlin's hostui.prompt_do(): end any old prompt, begin, buttons, show.
  if (word == "M600") {
    send("//action:paused\n", now);
    send("//action:prompt_end\n", now);
    send("//action:prompt_begin Nozzle Parked\n", now);
    send("//action:prompt_button Continue\n", now);
    send("//action:prompt_show\n", now);
  } else {
    send("//action:prompt_end\n", now);
    send(fmt::format("//action:prompt_begin {} Stop\n", word), now);
    send("//action:prompt_button Continue\n", now);
    send("//action:prompt_show\n", now);
  }
}

void MarlinModel::end_pause(double now) {
  waiting_for_user_ = false;
  send("//action:prompt_end\n", now);
  if (pause_word_ == "M600") send("//action:resumed\n", now);
  if (!pause_from_sd_) send_ok(now);
}

void MarlinModel::sd_command(const std::string& word, const std::string& command, double now) {
  if (word == "M20") {
    send("Begin file list\n", now);
    for (const auto& [name, content] : sd_files_) {
      send(fmt::format("{} {}\n", name, content.size()), now);
    }
    send("End file list\n", now);
  } else if (word == "M21") {
    send("echo:SD card ok\n", now);
  } else if (word == "M23") {
    const std::string name = file_argument(command);
    if (sd_files_.count(name)) {
      sd_selected_ = name;
      sd_pos_ = 0;
      send(fmt::format("File opened: {} Size: {}\n", name, sd_files_[name].size()), now);
      send("File selected\n", now);
    } else {
      send(fmt::format("open failed, File: {}.\n", name), now);
    }
  } else if (word == "M24") {
    if (!sd_selected_.empty()) sd_printing_ = true;
  } else if (word == "M25") {
    sd_printing_ = false;
  } else if (word == "M27") {
    if (!sd_selected_.empty()) {
      send(fmt::format("SD printing byte {}/{}\n", sd_pos_, sd_files_[sd_selected_].size()), now);
    } else {
      send("Not SD printing\n", now);
    }
  } else if (word == "M28") {
    saving_name_ = file_argument(command);
    sd_files_[saving_name_].clear();
    saving_ = true;
    send(fmt::format("Writing to file: {}\n", saving_name_), now);
  } else if (word == "M29") {
    saving_ = false;
    send("Done saving file.\n", now);
  } else if (word == "M30") {
    const std::string name = file_argument(command);
    if (sd_files_.erase(name)) send(fmt::format("File deleted:{}\n", name), now);
  } else if (word == "M524") {
    sd_printing_ = false;
    sd_selected_.clear();
    sd_pos_ = 0;
  }
}

void MarlinModel::feed_sd_line(double now) {
  const std::string& file = sd_files_[sd_selected_];
  while (sd_pos_ < file.size()) {
    std::size_t end = file.find('\n', sd_pos_);
    if (end == std::string::npos) end = file.size();
    std::string command = strip_comment(std::string_view(file).substr(sd_pos_, end - sd_pos_));
    sd_pos_ = std::min(file.size(), end + 1);
    if (!command.empty()) {
      queue_.push_back({std::move(command), true});
      return;
    }
  }
  sd_printing_ = false;
  sd_selected_.clear();
  sd_pos_ = 0;
  send("Done printing file\n", now);
}

void MarlinModel::finish(const std::string& command, bool from_sd, double now) {
  executed_.push_back(command);
  ++executed_count_;
  const std::string word = command_word(command);
  auto ok = [&] {
    if (!from_sd) send_ok(now);
  };
  if (word == "M105") {
    if (from_sd) return;
    if (chance(config_.faults.lose_ok)) {
      ++counts_.lost_oks;
    } else {
      send(fmt::format("ok {}\n", temperatures()), now);
    }
  } else if (word == "M114") {
    send(fmt::format("X:{:.2f} Y:{:.2f} Z:{:.2f} E:{:.2f} Count X:{} Y:{} Z:{}\n", x_, y_, z_, e_,
                     static_cast<long>(x_ * 80), static_cast<long>(y_ * 80),
                     static_cast<long>(z_ * 400)),
         now);
    ok();
  } else if (word == "M115") {
    send(fmt::format("FIRMWARE_NAME:{} SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin "
                     "PROTOCOL_VERSION:1.0 MACHINE_TYPE:rolypoly emulator EXTRUDER_COUNT:1\n",
                     config_.firmware_name),
         now);
    send("Cap:EMERGENCY_PARSER:1\n", now);
    send(fmt::format("Cap:AUTOREPORT_TEMP:{}\n", config_.autoreport_temp ? 1 : 0), now);
    send(fmt::format("Cap:ADVANCED_OK:{}\n", config_.advanced_ok ? 1 : 0), now);
    send(fmt::format("Cap:PROMPT_SUPPORT:{}\n", config_.host_prompts ? 1 : 0), now);
    send("Cap:SDCARD:1\n", now);
    ok();
  } else if ((word == "M600" || word == "M0" || word == "M1") && config_.host_prompts) {
    start_pause(word, from_sd, now);  // the ok comes when the user answers
  } else if (word == "M601") {
    // Prusa-Firmware during a host print: it asks the host to hold the job.
    send("// action:pause\n", now);
    ok();
  } else if (word == "M20" || word == "M21" || word == "M23" || word == "M24" || word == "M25" ||
             word == "M27" || word == "M28" || word == "M29" || word == "M30" || word == "M524") {
    sd_command(word, command, now);
    ok();
  } else {
    if (word == "M104" || word == "M109") hotend_target_ = word_value(command, 'S').value_or(0);
    if (word == "M140" || word == "M190") bed_target_ = word_value(command, 'S').value_or(0);
    if (word == "M109") hotend_ = hotend_target_;
    if (word == "M190") bed_ = bed_target_;
    if (word == "M155") autoreport_ms_ = word_value(command, 'S').value_or(0) * 1000.0;
    if (word == "G0" || word == "G1" || word == "G92") move(word, command);
    ok();
  }
}

void MarlinModel::one_shot_faults(double now) {
  if (executed_count_ == reset_after_) {
    reset_after_ = -1;
    ++counts_.resets;
    reboot(now);
  }
  if (executed_count_ == fatal_after_) {
    fatal_after_ = -1;
    ++counts_.fatal;
    kill(now);
  }
  if (executed_count_ == disconnect_after_) {
    disconnect_after_ = -1;
    ++counts_.disconnects;
    disconnected_ = true;
  }
  if (executed_count_ == reenumerate_after_) {
    reenumerate_after_ = -1;
    ++counts_.reenumerations;
    disconnected_ = reenumerating_ = true;
  }
}

}  // namespace rolypoly::printer
