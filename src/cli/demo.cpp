// `duet demo [--quick] [--out DIR]`: the whole system on the data in DUET_DATA (issue #6).
// Until every stage exists it runs what does and says plainly what is missing; it never
// pretends a missing stage ran.
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "command.hpp"
#include "common.hpp"

namespace duet::cli {
namespace {

struct DemoArgs {
  bool quick = false;
  std::string out = "duet-demo";
};

std::filesystem::path data_root() {
  const char* env = std::getenv("DUET_DATA");
  if (env != nullptr && *env != '\0') return env;
  return std::filesystem::path(DUET_SOURCE_DIR) / ".." / "shared" / "data";
}

void run(const DemoArgs& args) {
  fmt::print(
      "duet demo will, on the data in DUET_DATA ({}):\n"
      "  1. train the tracking HMM and the dual-input response model on the training trials\n"
      "  2. render a held-out person A over the real street background of vtest.avi\n"
      "  3. track A in that video with the annealed particle filter\n"
      "  4. generate the character B live with the windowed decoder (streaming)\n"
      "  5. composite B into the video and write the report into {}/\n\n",
      data_root().string(), args.out);
  fmt::print(
      "This build has the foundation only (motion-capture I/O, the body model, `duet info`,\n"
      "`duet convert`, `duet data fetch`). Missing stages, so nothing above runs yet:\n"
      "  motion model (issue #3), response (issue #4), tracking (issue #5),\n"
      "  compositing/report (issue #6), splitting (issue #7).\n");
}

void setup(CLI::App& root) {
  auto args = std::make_shared<DemoArgs>();
  auto* command = root.add_subcommand("demo", "Run the whole system on the data in DUET_DATA");
  command->add_flag("--quick", args->quick, "a short configuration (for CI)");
  command->add_option("--out", args->out, "output folder (default duet-demo/)");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(100, demo, setup);

}  // namespace duet::cli
