#include "cli/suggest.h"

#include <algorithm>
#include <limits>

#include <fmt/core.h>
#include <fmt/ranges.h>

namespace rolypoly::cli {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_distance) {
      best_distance = dist;
      best = c;
    }
  }
  if (best_distance == 0 || best_distance > 2 || 2 * best_distance >= word.size()) return {};
  return best;
}

namespace {

std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

bool is_option_of(const CLI::App& app, std::string_view word) {
  const std::string name(word.substr(0, word.find('=')));
  for (const std::string& n : option_names(app))
    if (n == name) return true;
  return false;
}

}  // namespace

std::string suggestion_for(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2) return {};
  std::vector<std::string> subcommands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    subcommands.push_back(sub->get_name());
  const std::string_view first = argv[1];
  if (first.empty() || first[0] == '-') {
    if (is_option_of(app, first)) return {};
    const std::string near = closest(first, option_names(app));
    return near.empty() ? "" : fmt::format("did you mean {}?", near);
  }
  const CLI::App* sub = nullptr;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
    if (s->get_name() == first) sub = s;
  if (sub == nullptr) {
    const std::string near = closest(first, subcommands);
    return near.empty() ? fmt::format("the commands are: {}", fmt::join(subcommands, ", "))
                        : fmt::format("did you mean `rolypoly {}`?", near);
  }
  for (int i = 2; i < argc; ++i) {
    const std::string_view w = argv[i];
    if (w.size() < 2 || w[0] != '-' || w == "--") continue;
    if (is_option_of(*sub, w)) continue;
    const std::string near = closest(w.substr(0, w.find('=')), option_names(*sub));
    if (!near.empty()) return fmt::format("did you mean {}?", near);
  }
  return {};
}

}  // namespace rolypoly::cli
