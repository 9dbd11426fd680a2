#include "cli/terminal.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

namespace rolypoly::cli {

TerminalOptions detect_terminal(bool quiet) {
  TerminalOptions options;
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const char* no_color = std::getenv("NO_COLOR");
  options.color = tty && (no_color == nullptr || no_color[0] == '\0');
  options.progress_bar = tty && !quiet;
  options.quiet = quiet;
  return options;
}

void Terminal::error(const Error& error, std::string_view hint) {
  end_bar_line();
  if (options_.color) {
    fmt::print(stderr, "\033[1;31merror:\033[0m {}\n", error.describe());
  } else {
    fmt::print(stderr, "error: {}\n", error.describe());
  }
  if (!hint.empty()) fmt::print(stderr, "  hint: {}\n", hint);
}

void Terminal::warning(std::string_view message) {
  end_bar_line();
  if (options_.color) {
    fmt::print(stderr, "\033[1;33mwarning:\033[0m {}\n", message);
  } else {
    fmt::print(stderr, "warning: {}\n", message);
  }
}

void Terminal::info(std::string_view message) {
  if (options_.quiet) return;
  end_bar_line();
  fmt::print(stderr, "{}\n", message);
}

ProgressFn Terminal::progress() {
  return [this](std::string_view stage, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      if (bar_drawn_) fmt::print(stderr, "\n");
      stage_ = std::string(stage);
      stage_start_ = now;
      bar_drawn_ = false;
    }
    if (!options_.progress_bar) return;
    // Only steps that take over a second get a bar: short ones would only flicker.
    if (now - stage_start_ < std::chrono::seconds(1) && fraction < 1.0) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    fmt::print(stderr, "\r{:<18} [{}{}] {:3.0f} %", stage_, std::string(filled, '#'),
               std::string(kWidth - filled, '.'), fraction * 100.0);
    std::fflush(stderr);
    bar_drawn_ = true;
  };
}

void Terminal::end_bar_line() {
  if (bar_drawn_) fmt::print(stderr, "\n");
  bar_drawn_ = false;
}

void Terminal::finish_progress() {
  if (bar_drawn_) fmt::print(stderr, "\n");
  bar_drawn_ = false;
  stage_.clear();
}

}  // namespace rolypoly::cli
