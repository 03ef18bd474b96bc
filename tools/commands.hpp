// Subcommand registry of the CLI: each tools/cmd_*.cpp adds itself with a static Registrar.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace hulk::cli {

// Register a subcommand on the app; the returned callback runs it and gives the exit code.
using Setup = std::function<std::function<int()>(CLI::App& app)>;

struct Command {
  const char* name;
  int order;  // position in --help
  Setup setup;
};

std::vector<Command>& registry();

// The command line as typed (for provenance records in output files).
std::string& command_line();

struct Registrar {
  Registrar(const char* name, int order, Setup setup) {
    registry().push_back({name, order, std::move(setup)});
  }
};

}  // namespace hulk::cli
