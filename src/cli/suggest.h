#pragma once
// "Did you mean" for misspelt subcommands and options (`desing`, `--heigth`).

#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

namespace rolypoly::cli {

// Edit distance with adjacent transpositions (optimal string alignment).
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word`, when it is close enough to be a slip (at most 2 edits,
// and fewer than half the word's length); "" otherwise.
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

// For a command line that failed to parse: a "did you mean" line for the first word that is
// neither a subcommand nor an option of the subcommand given, "" when there is none.
std::string suggestion_for(const CLI::App& app, int argc, const char* const* argv);

}  // namespace rolypoly::cli
