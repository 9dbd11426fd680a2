#pragma once
// Option checks whose messages say the valid range in the option's unit (CLI11's own range
// checks print the limits of double, 300 digits long).

#include <string>

#include <CLI/CLI.hpp>

namespace rolypoly::cli {

// Above 0, e.g. positive("mm", "--height 80").
CLI::Validator positive(const std::string& unit, const std::string& example);
// 0 or more.
CLI::Validator non_negative(const std::string& unit);
// lo ≤ value ≤ hi.
CLI::Validator within(double lo, double hi, const std::string& unit);

}  // namespace rolypoly::cli
