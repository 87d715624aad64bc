// How subcommands plug into `duet`: each src/cli/<name>.cpp defines a setup function that adds
// its CLI11 subcommand and registers it with DUET_REGISTER_COMMAND. A subcommand parses,
// validates, calls the library once and reports (STYLE.md "The house").
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace duet::cli {

using CommandSetup = std::function<void(CLI::App& root)>;

/// Registers a subcommand; `order` sorts `duet --help` (pipeline order). Returns true.
bool register_command(int order, const std::string& name, CommandSetup setup);
/// Adds every registered subcommand to the root app, in order.
void install_commands(CLI::App& root);

}  // namespace duet::cli

#define DUET_REGISTER_COMMAND(order, name, setup)      \
  static const bool duet_command_##name##_registered = \
      ::duet::cli::register_command(order, #name, setup)
