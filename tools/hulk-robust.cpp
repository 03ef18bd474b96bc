// hulk-robust: thin front end. Parses arguments, runs one subcommand, maps errors to exit codes:
// 0 ok, 1 defects or refusal, 2 unreadable input or bad options, 3 output failure,
// 130/143 interrupted by SIGINT/SIGTERM.
#include <algorithm>
#include <iostream>

#include "commands.hpp"
#include "suggest.hpp"
#include "hulk/bsp/bsp.hpp"
#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/malloc_huge_pages.hpp"

namespace hulk::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
std::string& command_line() {
  static std::string line;
  return line;
}
}  // namespace hulk::cli

int main(int argc, char** argv) {
  hulk::enable_malloc_huge_pages(argv);
  hulk::keep_freed_memory();
  using namespace hulk::cli;
  hulk::install_interrupt_cleanup("hulk-robust");
  for (int i = 0; i < argc; ++i) command_line() += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{"hulk-robust: exact adaptive hexahedral meshing of geological STL models"};
  app.set_version_flag("--version", std::string("hulk-robust ") + HULK_VERSION + " (kernel: " + hulk::kernel_name() + ")");
  app.require_subcommand(1);
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name);
    runners.emplace_back(sub, c.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    if (rc != 0)
      for (const auto& s : suggestions(app, argc, argv)) std::cerr << "hulk-robust: " << s << "\n";
    return rc == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const hulk::InputError& e) {
    std::cerr << "hulk-robust: error: " << e.what() << "\n";
    return 2;
  } catch (const hulk::ModelError& e) {
    std::cerr << "hulk-robust: error: " << e.what() << "\n";
    return 1;
  } catch (const hulk::OutputError& e) {
    std::cerr << "hulk-robust: error: " << e.what() << "\n";
    return 3;
  } catch (const std::bad_alloc&) {
    std::cerr << "hulk-robust: error: out of memory (lower --max-memory's estimate inputs: "
                 "--cells, --grid, --cycles, --max-cells)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hulk-robust: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
