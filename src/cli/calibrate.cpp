// `duet calibrate --images IMG… --board 9x6 --square MM --out cam.json [--json]`: Zhang's method
// on chessboard images (thesis §5.3.2); writes a camera file with the first view's extrinsics.
#include <fmt/format.h>

#include <regex>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/vision/camera.hpp"

namespace duet::cli {
namespace {

struct CalibrateArgs {
  std::vector<std::string> images;
  std::string board = "9x6";
  double square_mm = 0.0;
  std::string out;
  bool json = false;
};

void run(const CalibrateArgs& args) {
  std::vector<std::string> problems;
  ChessboardOptions board;
  std::smatch m;
  const std::regex board_pattern(R"((\d+)[xX×](\d+))");
  if (std::regex_match(args.board, m, board_pattern)) {
    board.inner_columns = std::stoi(m[1].str());
    board.inner_rows = std::stoi(m[2].str());
  } else {
    problems.push_back(fmt::format(
        "--board must be COLUMNSxROWS of inner corners, e.g. 9x6 (got '{}')", args.board));
  }
  board.square_mm = args.square_mm;
  for (const std::string& p : board.problems())
    problems.push_back(
        with_flag_names(p, {{"inner corners", "--board"}, {"square size", "--square"}}));
  throw_problems("calibrate", problems);
  const std::vector<std::filesystem::path> images(args.images.begin(), args.images.end());
  const CalibrationResult result = calibrate_from_chessboards(images, board);
  write_camera(args.out, result.camera);
  for (const auto& rejected : result.rejected_images)
    warn(fmt::format("{}: board not found; image not used", rejected));
  const Camera& c = result.camera;
  if (args.json) {
    print_json({{"out", args.out},
                {"rms_reprojection_px", result.rms_reprojection_px},
                {"used_images", result.used_images},
                {"rejected_images", result.rejected_images},
                {"width", c.width},
                {"height", c.height},
                {"fx", c.K(0, 0)},
                {"fy", c.K(1, 1)},
                {"cx", c.K(0, 2)},
                {"cy", c.K(1, 2)},
                {"dist", std::vector<double>(c.dist.data(), c.dist.data() + 5)}});
  } else {
    fmt::print(
        "{}: {}×{}, fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f}, RMS reprojection {:.3f} px ({} of {} "
        "images used)\n",
        args.out, c.width, c.height, c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2),
        result.rms_reprojection_px, result.used_images.size(), images.size());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* command = root.add_subcommand("calibrate",
                                      "Calibrate a camera from chessboard images (Zhang's method)");
  command->add_option("--images", args->images, "chessboard images of one camera")
      ->required()
      ->expected(1, -1);
  command->add_option("--board", args->board, "inner corners, COLUMNSxROWS (default 9x6)");
  command->add_option("--square", args->square_mm, "side of one board square, mm")->required();
  command->add_option("--out", args->out, "camera file (JSON) to write")->required();
  command->add_flag("--json", args->json, "print the result as JSON");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(50, calibrate, setup);

}  // namespace duet::cli
