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
      "The stages exist as commands, but the demo that chains them (issue #6) is not built yet,\n"
      "so nothing above runs from here. Run them one by one:\n"
      "  duet train hmm --input … --frame body --drop-first 1 --states N --out track.duet\n"
      "  duet train dual --pair A B --drop-first 1 --states N --out dual.duet\n"
      "  duet synth --motion A --camera cam.json --background vtest.avi --out frames/\n"
      "  duet track --silhouettes frames/silhouettes --camera cam.json --model track.duet --out a.csv\n"
      "  duet respond --model dual.duet --input a.csv --decoder windowed --out b.csv\n"
      "Missing: compositing, the viewer and the report (issue #6), so no video or page is made.\n");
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
