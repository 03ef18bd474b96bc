// "Did you mean" for mistyped subcommands and options: CLI11 (2.1) reports an unknown
// argument but does not suggest; the closest known name by edit distance does.
#pragma once
#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <vector>

namespace hulk::cli {

// Levenshtein distance (insert, delete, substitute; adjacent swaps count as two).
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The closest candidate within a third of the word's length (at least 1, at most 3 edits), or "".
inline std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::clamp<std::size_t>(word.size() / 3, 1, 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

// Suggestions for the arguments of a failed parse: an unknown first word against the
// subcommands, unknown --options against the options of the subcommand given.
inline std::vector<std::string> suggestions(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> out;
  if (argc < 2) return out;
  std::vector<std::string> subs;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) subs.push_back(s->get_name());
  const std::string first = argv[1];
  if (first.empty() || first[0] == '-') return out;
  if (std::find(subs.begin(), subs.end(), first) == subs.end()) {
    const std::string c = closest(first, subs);
    if (!c.empty()) out.push_back("unknown command '" + first + "': did you mean '" + c + "'?");
    return out;
  }
  CLI::App* sub = app.get_subcommand(first);
  std::vector<std::string> names;
  for (const CLI::Option* o : sub->get_options())
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0 || arg.size() < 3) continue;
    arg = arg.substr(0, arg.find('='));
    if (std::find(names.begin(), names.end(), arg) != names.end()) continue;
    const std::string c = closest(arg, names);
    if (!c.empty()) out.push_back("unknown option '" + arg + "': did you mean '" + c + "'?");
  }
  return out;
}

}  // namespace hulk::cli
