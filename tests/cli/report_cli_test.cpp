// `duet report` run as a user would. The picture data are checked against
// hand-worked values through the page's own DUET_DATA: a model file with planted parameters
// (a known 2 × 2 covariance block, planted transitions, known eigenvalues, well-separated states
// whose Viterbi path is obvious). Then a page from a model `duet train hmm` trains on a clip
// written here, checked for self-containedness and, where Chromium is installed, drawn in it
// (tests/browser/report_check.cjs). Bad inputs: a clear message, the exit status, no page.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <regex>

#include "duet/io/motion_clip.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/model/motion_model.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;
using test::duet_binary;
using test::quoted;
using test::read_text;
using test::run_command;
using test::run_text;
using test::TempDir;
using test::write_text;
using ::testing::HasSubstr;

// DUET_DATA as the page defines it: `const DUET_DATA = <json>;` in its own <script>.
nlohmann::json page_data(const fs::path& page) {
  const std::string html = read_text(page);
  static const std::string start = "const DUET_DATA = ";
  const std::size_t begin = html.find(start);
  const std::size_t end = html.find(";\n</script>", begin);
  if (begin == std::string::npos || end == std::string::npos) return nullptr;
  return nlohmann::json::parse(html.substr(begin + start.size(), end - begin - start.size()));
}

// The planted model: two points (6 coordinates), the identity basis on the first three, so a
// pose's reduced vector is its first point; eigenvalues 40, 30, 20, 6, 3, 1 (sum 100).
MotionModel planted_model() {
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(6, 3);
  basis(0, 0) = basis(1, 1) = basis(2, 2) = 1.0;
  Eigen::VectorXd eigenvalues(6);
  eigenvalues << 40, 30, 20, 6, 3, 1;
  Eigen::Matrix3d c0;
  c0 << 5, 2, 0.7,  //
      2, 2, 0.3,    //
      0.7, 0.3, 4;  // positive definite; only its top-left block [5 2; 2 2] is drawn
  std::vector<Gaussian> states{
      Gaussian(Eigen::Vector3d(10, -20, 0), c0),
      Gaussian(Eigen::Vector3d(100, 0, 0), 3 * Eigen::Matrix3d::Identity()),
      Gaussian(Eigen::Vector3d(0, 100, 5), 3 * Eigen::Matrix3d::Identity())};
  Eigen::Matrix3d a;
  a << 0.9, 0.095, 0.005,  // 0→1 drawn, 0→2 (0.005) not
      0.02, 0.97, 0.01,    // 1→0 drawn, 1→2 exactly 0.01: not *above* the threshold
      0.3, 0.0, 0.7;       // 2→0 drawn
  MotionModel model;
  model.points = {"a", "b"};
  model.fps = 30.0;
  model.frame = CoordinateFrame::Room;
  model.eigenspace = Eigenspace(Eigen::VectorXd::Zero(6), basis, eigenvalues);
  model.hmm = GaussianHmm(Eigen::Vector3d(0.5, 0.3, 0.2), a,
                          GaussianEmission(std::move(states), CovarianceType::Full));
  model.training = nlohmann::json::object();
  return model;
}

// Frames sitting on the state means in the order 0 0 1 1 2 2 0 (a path A allows).
MotionClip planted_clip() {
  const std::vector<Eigen::Vector3d> means{{10, -20, 0}, {100, 0, 0}, {0, 100, 5}};
  const std::vector<int> path{0, 0, 1, 1, 2, 2, 0};
  MotionClip clip;
  clip.point_names = {"a", "b"};
  clip.fps = 30.0;
  clip.positions_mm = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(path.size()), 6);
  for (std::size_t t = 0; t < path.size(); ++t)
    clip.positions_mm.row(static_cast<Eigen::Index>(t)).head<3>() = means[path[t]].transpose();
  return clip;
}

class PlantedReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    save_motion_model(*dir_ / "planted.duet", planted_model());
    write_pose_csv(*dir_ / "planted.csv", planted_clip());
    std::string output;
    status_ =
        run_text("report --model " + quoted(*dir_ / "planted.duet") + " --input " +
                     quoted(*dir_ / "planted.csv") + " --out " + quoted(*dir_ / "planted.html"),
                 &output);
    output_ = new std::string(output);
    data_ = new nlohmann::json(status_ == 0 ? page_data(*dir_ / "planted.html") : nullptr);
  }
  static void TearDownTestSuite() {
    delete data_;
    delete output_;
    delete dir_;
  }
  void SetUp() override {
    ASSERT_EQ(status_, 0) << *output_;
    ASSERT_TRUE(data_->is_object());
    ASSERT_EQ((*data_)["models"].size(), 1u);
  }
  const nlohmann::json& model() const { return (*data_)["models"][0]; }

  static TempDir* dir_;
  static int status_;
  static std::string* output_;
  static nlohmann::json* data_;
};
TempDir* PlantedReport::dir_ = nullptr;
int PlantedReport::status_ = -1;
std::string* PlantedReport::output_ = nullptr;
nlohmann::json* PlantedReport::data_ = nullptr;

// Rounding of a handful of double operations on values of order 10–100.
constexpr double kTight = 1e-9;

TEST_F(PlantedReport, EllipseIsTheOneSigmaContourOfTheTopLeftBlock) {
  const auto& e = model()["ellipses"][0];
  EXPECT_EQ(e["state"], 0);
  EXPECT_NEAR(e["mean"][0].get<double>(), 10.0, kTight);
  EXPECT_NEAR(e["mean"][1].get<double>(), -20.0, kTight);
  const auto xs = e["x"].get<std::vector<double>>();
  const auto ys = e["y"].get<std::vector<double>>();
  ASSERT_EQ(xs.size(), 64u);
  ASSERT_EQ(ys.size(), 64u);
  // [5 2; 2 2] has eigenvalues 6 and 1 with eigenvectors (2, 1)/√5 and (−1, 2)/√5: semi-axes
  // √6 and 1. Point 0 (θ = 0) ends the major axis, point 16 (θ = π/2) the minor one.
  const double r5 = std::sqrt(5.0);
  EXPECT_NEAR(xs[0], 10.0 + std::sqrt(6.0) * 2.0 / r5, kTight);
  EXPECT_NEAR(ys[0], -20.0 + std::sqrt(6.0) * 1.0 / r5, kTight);
  EXPECT_NEAR(xs[16], 10.0 - 1.0 / r5, kTight);
  EXPECT_NEAR(ys[16], -20.0 + 2.0 / r5, kTight);
  EXPECT_NEAR(xs[32], 10.0 - std::sqrt(6.0) * 2.0 / r5, kTight);
  // Every outline point is at Mahalanobis distance 1: Σ⁻¹ = [2 −2; −2 5] / 6.
  double farthest = 0.0, nearest = 1e9;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double dx = xs[i] - 10.0, dy = ys[i] + 20.0;
    EXPECT_NEAR((2 * dx * dx - 4 * dx * dy + 5 * dy * dy) / 6.0, 1.0, kTight) << i;
    farthest = std::max(farthest, std::hypot(dx, dy));
    nearest = std::min(nearest, std::hypot(dx, dy));
  }
  EXPECT_NEAR(farthest, std::sqrt(6.0), kTight);
  EXPECT_NEAR(nearest, 1.0, kTight);
  // States 1 and 2: 3·I, circles of radius √3.
  for (int s = 1; s <= 2; ++s) {
    const auto& c = model()["ellipses"][s];
    for (std::size_t i = 0; i < 64; ++i)
      EXPECT_NEAR(std::hypot(c["x"][i].get<double>() - c["mean"][0].get<double>(),
                             c["y"][i].get<double>() - c["mean"][1].get<double>()),
                  std::sqrt(3.0), kTight);
  }
  EXPECT_EQ(model()["sigma"], 1.0);
}

TEST_F(PlantedReport, TransitionsAboveOnePercentAreExactlyThePlantedOnes) {
  const auto& t = model()["transitions"];
  ASSERT_EQ(t.size(), 3u) << t.dump();
  const std::vector<std::tuple<int, int, double>> expected{
      {0, 1, 0.095}, {1, 0, 0.02}, {2, 0, 0.3}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(t[i]["from"], std::get<0>(expected[i]));
    EXPECT_EQ(t[i]["to"], std::get<1>(expected[i]));
    EXPECT_DOUBLE_EQ(t[i]["p"].get<double>(), std::get<2>(expected[i]));
  }
  const auto& a = model()["transition_matrix"];
  ASSERT_EQ(a.size(), 3u);
  EXPECT_DOUBLE_EQ(a[1][2].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(a[2][1].get<double>(), 0.0);
}

TEST_F(PlantedReport, EnergyCurveOfKnownEigenvalues) {
  const auto curve = model()["energy_curve"].get<std::vector<double>>();
  // 40, 30, 20, 6, 3, 1 of 100.
  const std::vector<double> expected{0.40, 0.70, 0.90, 0.96, 0.99, 1.00};
  ASSERT_EQ(curve.size(), expected.size());
  for (std::size_t i = 0; i < curve.size(); ++i) EXPECT_NEAR(curve[i], expected[i], 1e-12) << i;
  EXPECT_EQ(model()["dims"], 3);
  EXPECT_NEAR(model()["kept_energy"].get<double>(), 0.9, 1e-12);
}

TEST_F(PlantedReport, PointsAreTheFramesInThePlaneColouredByViterbiState) {
  const auto& p = model()["points"];
  EXPECT_EQ(p["state"].get<std::vector<int>>(), (std::vector<int>{0, 0, 1, 1, 2, 2, 0}));
  EXPECT_EQ(p["frame"].get<std::vector<int>>(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(p["x"].get<std::vector<double>>(), (std::vector<double>{10, 10, 100, 100, 0, 0, 10}));
  EXPECT_EQ(p["y"].get<std::vector<double>>(),
            (std::vector<double>{-20, -20, 0, 0, 100, 100, -20}));
  EXPECT_EQ((*data_)["charts"], 3);
}

TEST_F(PlantedReport, TwoSigmaEllipsesAreTwiceAsLarge) {
  const fs::path page = *dir_ / "two_sigma.html";
  ASSERT_EQ(run_text("report --model " + quoted(*dir_ / "planted.duet") + " --sigma 2 --out " +
                     quoted(page)),
            0);
  const nlohmann::json data = page_data(page);
  const auto& e = data["models"][0]["ellipses"][0];
  EXPECT_NEAR(e["x"][0].get<double>(), 10.0 + 2.0 * std::sqrt(6.0) * 2.0 / std::sqrt(5.0), kTight);
  EXPECT_NEAR(e["y"][16].get<double>(), -20.0 + 2.0 * 2.0 / std::sqrt(5.0), kTight);
  EXPECT_TRUE(data["models"][0]["points"]["x"].empty());  // no --input: no frames drawn
}

// A clip of three points moving on different sinusoids: enough variance for a 3-state model.
MotionClip wavy_clip() {
  MotionClip clip;
  clip.point_names = {"p", "q", "r"};
  clip.fps = 30.0;
  clip.positions_mm.resize(120, 9);
  for (Eigen::Index t = 0; t < 120; ++t) {
    const double s = 2.0 * std::numbers::pi * static_cast<double>(t) / 40.0;
    clip.positions_mm.row(t) << 300 * std::sin(s), 1000, 0, 0, 1200 + 150 * std::cos(s), 50,
        200 * std::sin(2 * s), 900, 100 * std::cos(3 * s) + 30 * std::sin(s);
  }
  return clip;
}

TEST(ReportCli, PageFromATrainedModelIsSelfContainedAndDrawsInChromium) {
  TempDir dir;
  write_pose_csv(dir / "wavy.csv", wavy_clip());
  std::string output;
  // Only its standard output (the JSON summary) goes to the metrics file.
  ASSERT_EQ(
      run_command(test::stdout_only(test::duet_command(
                      "train hmm --input " + quoted(dir / "wavy.csv") +
                      " --frame room --states 3 --seed 2 --json --out " + quoted(dir / "m.duet"))) +
                      " > " + quoted(dir / "train.json"),
                  &output),
      0)
      << output;
  // As `duet eval respond --plot` and `duet eval track --plot` write them; frame 2 has a gap.
  write_text(dir / "respond.csv",
             "frame,standard_mm,windowed_mm\n0,10,12\n1,11,9\n2,,8\n3,14,10\n");
  write_text(dir / "track_error.csv",
             "frame,time_s,error_mm\n0,0,150\n1,0.0333,160\n2,0.0667,140\n");
  cv::Mat still(60, 80, CV_8UC3, cv::Scalar(40, 120, 200));
  ASSERT_TRUE(cv::imwrite((dir / "still.png").string(), still));
  write_text(dir / "viewer.html", "<!DOCTYPE html><title>viewer</title><p>viewer</p>\n");

  const fs::path page = dir / "report.html";
  ASSERT_EQ(run_text("report --out " + quoted(page) + " --model " + quoted(dir / "m.duet") +
                         " --input " + quoted(dir / "wavy.csv") + " --metrics " +
                         quoted(dir / "train.json") + " --errors " + quoted(dir / "respond.csv") +
                         " " + quoted(dir / "track_error.csv") + " --stills " +
                         quoted(dir / "still.png") + " --captions 'a still' --viewer viewer.html" +
                         " --title 'Report <test>' --json 2>/dev/null",
                     &output),
            0)
      << output;
  const nlohmann::json summary = nlohmann::json::parse(output);
  EXPECT_EQ(summary["charts"], 5);  // two error charts + three model pictures
  EXPECT_EQ(summary["models"][0]["states"], 3);
  EXPECT_EQ(summary["models"][0]["points"], 120);

  const std::string html = read_text(page);
  // Self-contained: no element loads or links anything but the relative viewer page.
  std::smatch match;
  const std::regex external(R"re((src|href)\s*=\s*["']?\s*(https?:|//|file:))re",
                            std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, match, external)) << match.str();
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_THAT(html, HasSubstr("<title>Report &lt;test&gt;</title>"));

  const nlohmann::json data = page_data(page);
  ASSERT_EQ(data["error_charts"].size(), 2u);
  const auto& respond = data["error_charts"][0];
  EXPECT_EQ(respond["title"], "respond");
  EXPECT_EQ(respond["y_label"], "error (mm)");
  ASSERT_EQ(respond["series"].size(), 2u);
  EXPECT_EQ(respond["series"][0]["name"], "standard");
  EXPECT_EQ(respond["series"][1]["name"], "windowed");
  EXPECT_EQ(respond["series"][0]["values"].dump(), "[10.0,11.0,null,14.0]");
  EXPECT_EQ(respond["x"].get<std::vector<double>>(), (std::vector<double>{0, 1, 2, 3}));
  const auto& track = data["error_charts"][1];
  ASSERT_EQ(track["series"].size(), 1u);  // time_s is not a series
  EXPECT_EQ(track["series"][0]["name"], "error");
  EXPECT_EQ(track["series"][0]["values"].get<std::vector<double>>(),
            (std::vector<double>{150, 160, 140}));
  EXPECT_EQ(data["metrics"]["train"]["states"], 3);
  ASSERT_EQ(data["stills"].size(), 1u);
  EXPECT_EQ(data["stills"][0]["caption"], "a still");
  EXPECT_THAT(data["stills"][0]["src"].get<std::string>(),
              HasSubstr("data:image/png;base64,iVBORw0KGgo"));
  EXPECT_EQ(data["viewer_href"], "viewer.html");

  if (!test::browser_available()) GTEST_SKIP() << "no Chromium/node/playwright-core here";
  const int transitions = static_cast<int>(data["models"][0]["transitions"].size());
  ASSERT_EQ(test::run_browser_check("report_check.cjs",
                                    fmt::format("{} 5 3 {} 1", quoted(page), transitions), &output),
            0)
      << output;
}

// One bad input each: the exit status, a message naming the problem, and no page left behind.
struct BadInput {
  std::string name;
  std::string arguments;  // {dir} is the test folder
  int status;
  std::string message;
};

void PrintTo(const BadInput& input, std::ostream* out) { *out << input.name; }

class ReportBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(ReportBadInput, FailsClearlyAndLeavesNoPage) {
  TempDir dir;
  write_text(dir / "ok.csv", "frame,standard_mm\n0,1\n1,2\n");
  write_text(dir / "bad_value.csv", "frame,standard_mm,windowed_mm\n0,1,2\n1,x,3\n");
  write_text(dir / "short_row.csv", "frame,standard_mm,windowed_mm\n0,1,2\n1,3\n");
  write_text(dir / "no_series.csv", "frame,time_s\n0,0\n");
  write_text(dir / "not_png.png", "this is text, not an image\n");
  write_text(dir / "broken.json", "{\"a\": 1,,}\n");
  std::string arguments = GetParam().arguments;
  for (std::size_t at; (at = arguments.find("{dir}")) != std::string::npos;)
    arguments.replace(at, 5, dir.path().string());
  const std::size_t files_before =
      static_cast<std::size_t>(std::distance(fs::directory_iterator(dir.path()), {}));
  std::string output;
  EXPECT_EQ(run_text("report --out " + quoted(dir / "out.html") + " " + arguments, &output),
            GetParam().status)
      << output;
  EXPECT_THAT(output, HasSubstr(GetParam().message));
  EXPECT_FALSE(fs::exists(dir / "out.html"));
  EXPECT_EQ(static_cast<std::size_t>(std::distance(fs::directory_iterator(dir.path()), {})),
            files_before)
      << "a temporary file was left behind";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ReportBadInput,
    ::testing::Values(
        BadInput{"BadNumber", "--errors {dir}/bad_value.csv", 3,
                 "bad_value.csv:3: a number (or an empty field / nan for a gap) in "
                 "column 'standard_mm', got 'x'"},
        BadInput{"ShortRow", "--errors {dir}/short_row.csv", 3,
                 "short_row.csv:3: 3 fields as the header has, got 2"},
        BadInput{"NoSeries", "--errors {dir}/no_series.csv", 3,
                 "at least one column of values besides frame and time_s"},
        BadInput{"NotAnImage", "--errors {dir}/ok.csv --stills {dir}/not_png.png", 3,
                 "not_png.png (byte offset 0): a PNG or JPEG image"},
        BadInput{"BrokenJson", "--metrics {dir}/broken.json", 3, "broken.json (byte offset"},
        BadInput{"MissingFiles", "--errors {dir}/none.csv --stills {dir}/none.png", 2,
                 "--stills '"},
        BadInput{"AbsoluteViewer", "--viewer http://example.com/v.html", 2,
                 "must be a relative path"},
        BadInput{"Nothing", "", 2, "nothing to report"},
        BadInput{"InputWithoutModel", "--input {dir}/ok.csv", 2, "--input needs --model"},
        BadInput{"CaptionsMismatch", "--errors {dir}/ok.csv --captions a b", 2,
                 "--captions gives 2 captions for 0 --stills"}),
    [](const ::testing::TestParamInfo<BadInput>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace duet
