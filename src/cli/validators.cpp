#include "cli/validators.h"

#include <charconv>
#include <cmath>
#include <optional>

#include <fmt/core.h>

namespace rolypoly::cli {
namespace {

std::optional<double> number(const std::string& text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string with_unit(const std::string& unit) { return unit.empty() ? "" : " " + unit; }

}  // namespace

CLI::Validator positive(const std::string& unit, const std::string& example) {
  return CLI::Validator(
      [unit, example](std::string& text) -> std::string {
        const std::optional<double> v = number(text);
        if (v && *v > 0) return {};
        return fmt::format("must be a number above 0{}, e.g. {} (not \"{}\")", with_unit(unit),
                           example, text);
      },
      "> 0" + with_unit(unit));
}

CLI::Validator non_negative(const std::string& unit) {
  return CLI::Validator(
      [unit](std::string& text) -> std::string {
        const std::optional<double> v = number(text);
        if (v && *v >= 0) return {};
        return fmt::format("must be a number, 0{} or more (not \"{}\")", with_unit(unit), text);
      },
      ">= 0" + with_unit(unit));
}

CLI::Validator within(double lo, double hi, const std::string& unit) {
  return CLI::Validator(
      [lo, hi, unit](std::string& text) -> std::string {
        const std::optional<double> v = number(text);
        if (v && *v >= lo && *v <= hi) return {};
        return fmt::format("must be a number from {:g} to {:g}{} (not \"{}\")", lo, hi,
                           with_unit(unit), text);
      },
      fmt::format("{:g}..{:g}{}", lo, hi, with_unit(unit)));
}

}  // namespace rolypoly::cli
