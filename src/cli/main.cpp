// duet: the command-line front end. Every subcommand registers itself (command.hpp); main parses,
// runs it, and maps duet's errors to one line on standard error and an exit status:
//   1 error in the data or a computation, 2 bad usage or options, 3 unreadable input file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "command.hpp"
#include "duet/io/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "duet — learn how two people move together, track a person in video, and drive a "
      "character that answers them"};
  app.set_version_flag("--version", std::string("duet ") + DUET_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  duet::cli::install_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; its own codes (105 for a value outside a set, 106 for a missing
    // option, …) become the one status for bad usage. --help and --version stay 0.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const duet::ParseError& e) {
    fmt::print(stderr, "duet: error: {}\n", e.what());
    return 3;
  } catch (const duet::InvalidArgument& e) {
    fmt::print(stderr, "duet: error: {}\n", e.what());
    return 2;
  } catch (const duet::Error& e) {
    fmt::print(stderr, "duet: error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "duet: internal error: {}\n", e.what());
    return 1;
  }
  return 0;
}
