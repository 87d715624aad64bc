// `duet export` and `duet respond --out B.bvh` run as a user would (docs/body.md): a real
// trial's positions fitted onto its own skeleton come back through the BVH reader; CSV and TRC
// copies; a BVH without a skeleton, names that match no joint and an unreadable skeleton are
// refused with a clear message, the right exit status and no output.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "duet/io/motion_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using test::data_dir;
using test::duet;
using test::duet_binary;
using test::quoted;
using test::run_command;
using test::TempDir;

// Runs duet with `arguments`; stdout (JSON) parsed into `json` on success, stderr into `errors`.
int run_duet(const std::string& arguments, nlohmann::json* json, std::string* errors) {
  std::string out;
  const int status = test::run_split(arguments, &out, errors);
  if (status == 0 && json) *json = nlohmann::json::parse(out);
  return status;
}

MotionClip read_mm(const std::filesystem::path& path, std::optional<double> mm_per_unit = {}) {
  ReadOptions options;
  options.mm_per_unit = mm_per_unit;
  return read_motion(path, options).clip;
}

// 19_01 without its T-pose, as positions (pose CSV), made with `duet convert`.
std::filesystem::path positions_csv(const TempDir& dir) {
  const auto csv = dir / "19_01.csv";
  EXPECT_EQ(run_command(duet() + " convert " + quoted(data_dir() / "cmu/19_01.bvh") + " " +
                        quoted(csv) + " --unit cmu --drop-first 1 2>/dev/null"),
            0);
  return csv;
}

TEST(ExportCli, BvhFittedOntoTheTrialsOwnSkeletonReproducesItsPositions) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  const auto csv = positions_csv(dir);
  nlohmann::json summary;
  std::string errors;
  ASSERT_EQ(run_duet("export --motion " + quoted(csv) + " --out " + quoted(dir / "fit.bvh") +
                         " --skeleton " + quoted(data_dir() / "cmu/19_01.bvh") +
                         " --skeleton-unit cmu --json",
                     &summary, &errors),
            0)
      << errors;
  EXPECT_EQ(summary["format"], "bvh");
  EXPECT_EQ(summary["frames"], 303);
  EXPECT_EQ(summary["fit"]["matched_points"], 38);
  EXPECT_TRUE(summary["fit"]["ignored_points"].empty());
  // Same bounds as the library test (tests/io/skeleton_fit_test.cpp, measured ≈ 0.005 mm mean):
  // the pose CSV's shortest round-trip decimals change nothing measurable.
  EXPECT_LT(summary["fit"]["rms_mm_mean"].get<double>(), 0.05);
  EXPECT_LT(summary["fit"]["max_point_error_mm"].get<double>(), 1.0);

  // Independently of the report: read the written BVH back and compare every point.
  const MotionClip target = read_mm(csv);
  const MotionClip fitted = read_mm(dir / "fit.bvh", kCmuUnitMm);
  ASSERT_EQ(fitted.frames(), target.frames());
  EXPECT_DOUBLE_EQ(fitted.fps, 120.0);
  double worst = 0.0;
  for (Eigen::Index p = 0; p < target.points(); ++p) {
    const Eigen::Index q = fitted.index_of(target.point_names[static_cast<std::size_t>(p)]);
    ASSERT_GE(q, 0);
    for (Eigen::Index f = 0; f < target.frames(); ++f)
      worst = std::max(worst, (fitted.point(f, q) - target.point(f, p)).norm());
  }
  EXPECT_LT(worst, 1.0);
}

TEST(ExportCli, CsvAndTrcAreWrittenAsTheyAre) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  const auto csv = positions_csv(dir);
  const MotionClip original = read_mm(csv);
  for (const char* name : {"copy.trc", "copy.csv"}) {
    SCOPED_TRACE(name);
    nlohmann::json summary;
    ASSERT_EQ(
        run_duet("export --motion " + quoted(csv) + " --out " + quoted(dir / name) + " --json",
                 &summary, nullptr),
        0);
    EXPECT_FALSE(summary.contains("fit"));
    const MotionClip copy = read_mm(dir / name);
    ASSERT_EQ(copy.frames(), original.frames());
    ASSERT_EQ(copy.point_names, original.point_names);
    // TRC keeps a few decimals of a millimetre; pose CSV is exact.
    EXPECT_LT((copy.positions_mm - original.positions_mm).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(ExportCli, BvhWithoutASkeletonIsABadOption) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  const auto csv = positions_csv(dir);
  std::string errors;
  EXPECT_EQ(run_duet("export --motion " + quoted(csv) + " --out " + quoted(dir / "b.bvh"), nullptr,
                     &errors),
            2);
  EXPECT_NE(errors.find("BVH output needs --skeleton"), std::string::npos) << errors;
  EXPECT_EQ(run_duet("export --motion " + quoted(csv) + " --out " + quoted(dir / "b.xyz"), nullptr,
                     &errors),
            2);
  EXPECT_NE(errors.find(".csv (pose CSV), .trc or .bvh"), std::string::npos) << errors;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.bvh"));
  EXPECT_FALSE(std::filesystem::exists(dir / "b.xyz"));
}

TEST(ExportCli, PointsThatNameNoJointAreRefusedWithoutOutput) {
  DUET_REQUIRE_DATA("hhi/shaking/pair_1_rec_1_user_1.txt");
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  std::string errors;
  EXPECT_EQ(
      run_duet("export --motion " + quoted(data_dir() / "hhi/shaking/pair_1_rec_1_user_1.txt") +
                   " --out " + quoted(dir / "b.bvh") + " --skeleton " +
                   quoted(data_dir() / "cmu/19_01.bvh"),
               nullptr, &errors),
      2);
  EXPECT_NE(errors.find("none of its 8 points names a joint"), std::string::npos) << errors;
  EXPECT_NE(errors.find("19_01.bvh"), std::string::npos) << errors;
  EXPECT_NE(errors.find("torso"), std::string::npos) << errors;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.bvh"));
}

TEST(ExportCli, UnreadableSkeletonIsExitThree) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir dir;
  const auto csv = positions_csv(dir);
  test::write_text(dir / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  std::string errors;
  EXPECT_EQ(run_duet("export --motion " + quoted(csv) + " --out " + quoted(dir / "b.bvh") +
                         " --skeleton " + quoted(dir / "broken.bvh"),
                     nullptr, &errors),
            3);
  EXPECT_NE(errors.find("broken.bvh"), std::string::npos) << errors;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.bvh"));
}

TEST(RespondCli, WritesBvhOnTheGivenSkeleton) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  const auto cmu = data_dir() / "cmu";
  ASSERT_EQ(run_command(duet() + " train dual --pair " + quoted(cmu / "18_01.bvh") + " " +
                        quoted(cmu / "19_01.bvh") +
                        " --drop-first 1 --unit cmu --states 6 --iterations 20 --seed 2 --out " +
                        quoted(dir / "cmu.duet") + " 2>/dev/null >/dev/null"),
            0);
  const std::string respond = "respond --model " + quoted(dir / "cmu.duet") + " --input " +
                              quoted(cmu / "18_01.bvh") +
                              " --drop-first 1 --unit cmu --decoder standard --out ";
  std::string errors;
  // Refused before any decoding: no skeleton for a .bvh output.
  EXPECT_EQ(run_duet(respond + quoted(dir / "b.bvh"), nullptr, &errors), 2);
  EXPECT_NE(errors.find("--out-skeleton"), std::string::npos) << errors;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.bvh"));

  nlohmann::json summary;
  ASSERT_EQ(run_duet(respond + quoted(dir / "b.bvh") + " --out-skeleton " +
                         quoted(cmu / "19_01.bvh") + " --json",
                     &summary, &errors),
            0)
      << errors;
  EXPECT_EQ(summary["fit"]["matched_points"], 38);
  // The same B as pose CSV, to compare the BVH's positions with.
  ASSERT_EQ(run_duet(respond + quoted(dir / "b.csv"), nullptr, &errors), 0) << errors;
  const MotionClip generated = read_mm(dir / "b.csv");
  const MotionClip fitted = read_mm(dir / "b.bvh", kCmuUnitMm);
  ASSERT_EQ(fitted.frames(), generated.frames());
  EXPECT_DOUBLE_EQ(fitted.fps, 30.0);
  // B is rebuilt from a few PCA dimensions, so its bone lengths are not exactly the skeleton's
  // and the fit cannot be exact; the report's mean RMS is what the BVH holds, and the BVH must
  // agree with it (mean of per-frame RMS over the re-read file, within 1 %).
  double rms_sum = 0.0;
  for (Eigen::Index f = 0; f < generated.frames(); ++f) {
    double squares = 0.0;
    for (Eigen::Index p = 0; p < generated.points(); ++p) {
      const Eigen::Index q = fitted.index_of(generated.point_names[static_cast<std::size_t>(p)]);
      squares += (fitted.point(f, q) - generated.point(f, p)).squaredNorm();
    }
    rms_sum += std::sqrt(squares / static_cast<double>(generated.points()));
  }
  const double rms_mean = rms_sum / static_cast<double>(generated.frames());
  EXPECT_NEAR(rms_mean, summary["fit"]["rms_mm_mean"].get<double>(),
              0.01 * summary["fit"]["rms_mm_mean"].get<double>() + 1e-3);
  // And it is a fit, not noise: far below the size of a person (measured ≈ 15 mm).
  EXPECT_LT(rms_mean, 50.0);
}

}  // namespace
}  // namespace duet
