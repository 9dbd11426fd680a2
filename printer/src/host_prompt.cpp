#include "printer/host_prompt.h"

#include <charconv>

namespace rolypoly::printer {
namespace {

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
  if (prefix.size() > s.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (lower(s[i]) != lower(prefix[i])) return false;
  }
  return true;
}

}  // namespace

PromptAssembler::Change PromptAssembler::feed(std::string_view action, std::string_view argument) {
  if (action == "prompt_begin") {
    // A new prompt replaces whatever was on show (Marlin ends the old one first anyway).
    building_ = HostPrompt{std::string(argument), {}};
    if (shown_) {
      shown_.reset();
      return Change::kClosed;
    }
    return Change::kNone;
  }
  if (action == "prompt_button" || action == "prompt_choice") {
    if (building_) building_->choices.emplace_back(argument);
    return Change::kNone;
  }
  if (action == "prompt_show") {
    if (!building_) return Change::kNone;
    // A prompt without buttons still needs an answer to go on: Marlin's default is one
    // acknowledging button.
    if (building_->choices.empty()) building_->choices.emplace_back("Continue");
    shown_ = std::move(building_);
    building_.reset();
    return Change::kShown;
  }
  if (action == "prompt_end") {
    building_.reset();
    if (!shown_) return Change::kNone;
    shown_.reset();
    return Change::kClosed;
  }
  return Change::kNone;
}

std::optional<int> choice_index(const HostPrompt& prompt, std::string_view answer) {
  while (!answer.empty() && answer.front() == ' ') answer.remove_prefix(1);
  while (!answer.empty() && answer.back() == ' ') answer.remove_suffix(1);
  if (answer.empty()) return std::nullopt;
  int n = -1;
  const auto [p, ec] = std::from_chars(answer.data(), answer.data() + answer.size(), n);
  if (ec == std::errc() && p == answer.data() + answer.size()) {
    if (n >= 0 && static_cast<std::size_t>(n) < prompt.choices.size()) return n;
    return std::nullopt;
  }
  for (std::size_t i = 0; i < prompt.choices.size(); ++i) {
    if (starts_with_nocase(prompt.choices[i], answer)) return static_cast<int>(i);
  }
  return std::nullopt;
}

}  // namespace rolypoly::printer
