// The `duet eval` parent subcommand, shared by `eval respond` and the evaluations
// of other stages (`eval track`, `eval combined`): each adds its own child to the one parent
// this returns.
#pragma once

#include <CLI/CLI.hpp>

namespace duet::cli {

/// The "eval" subcommand of `root`, created on the first call (it requires one child).
CLI::App* eval_command(CLI::App& root);

}  // namespace duet::cli
