#pragma once
// The printer's questions to the user (Marlin's HOST_PROMPT_SUPPORT): a prompt arrives as
// host actions `//action:prompt_begin <text>`, `prompt_button <label>` (or `prompt_choice`),
// then `prompt_show`; `prompt_end` closes it. The host answers with `M876 S<index>`.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rolypoly::printer {

struct HostPrompt {
  std::string text;
  std::vector<std::string> choices;  // index i is answered with M876 S<i>
};

class PromptAssembler {
 public:
  enum class Change { kNone, kShown, kClosed };
  // One host action, e.g. ("prompt_button", "Continue"). Other actions change nothing.
  Change feed(std::string_view action, std::string_view argument);
  // The prompt on show, if any.
  const std::optional<HostPrompt>& shown() const { return shown_; }
  void close() { shown_.reset(), building_.reset(); }

 private:
  std::optional<HostPrompt> building_, shown_;
};

// The index of the choice an answer names: a number ("1"), or a label, case-insensitive,
// whole or as a prefix ("cont" for "Continue"). Empty when it names none of them.
std::optional<int> choice_index(const HostPrompt& prompt, std::string_view answer);

}  // namespace rolypoly::printer
