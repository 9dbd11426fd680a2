#pragma once
// What the CLI writes to the terminal: errors and logs on stderr, a progress bar when
// stderr is a terminal, colour unless NO_COLOR is set. Results go to stdout elsewhere.

#include <chrono>
#include <string>
#include <string_view>

#include "core/progress.h"
#include "core/result.h"

namespace rolypoly::cli {

struct TerminalOptions {
  bool color = false;         // stderr is a tty and NO_COLOR is unset
  bool progress_bar = false;  // stderr is a tty and not --quiet
  bool quiet = false;
};

TerminalOptions detect_terminal(bool quiet);

class Terminal {
 public:
  explicit Terminal(TerminalOptions options) : options_(options) {}

  // Each ends a progress bar's line first, so that messages never run into a bar.
  void error(const Error& error, std::string_view hint = {});
  void warning(std::string_view message);
  void info(std::string_view message);  // suppressed by --quiet

  // A progress callback that draws a bar for stages that run longer than a second.
  ProgressFn progress();
  void finish_progress();

  const TerminalOptions& options() const { return options_; }

 private:
  void end_bar_line();

  TerminalOptions options_;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_{};
  bool bar_drawn_ = false;
};

}  // namespace rolypoly::cli
