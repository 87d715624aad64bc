#include "eval.hpp"

namespace duet::cli {

CLI::App* eval_command(CLI::App& root) {
  for (CLI::App* existing : root.get_subcommands([](CLI::App*) { return true; })) {
    if (existing->get_name() == "eval") return existing;
  }
  CLI::App* eval =
      root.add_subcommand("eval", "Measure a stage against held-out real data (errors in mm)");
  eval->require_subcommand(1);
  return eval;
}

}  // namespace duet::cli
