// `duet view` end to end: two synthetic body-vertex clips standing 1 m
// apart, A raising its right arm, become one self-contained HTML page whose DUET_DATA holds the
// rounded coordinates, the body's bones and the error curves; headless Chromium then checks the
// page draws both figures and scrubs (tests/browser/viewer_check.cjs). Bad input writes nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <regex>

#include "duet/body/body_model.hpp"
#include "duet/io/pose_csv.hpp"
#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A standing pose of the 20 body vertices (mm, Y up, facing +Z), centred on x = 0.
const double kPose[kBodyVertexCount][3] = {
    {0, 1750, 0},    {0, 1500, 0},    {0, 1300, 0},   {0, 950, 0},      // head … pelvis
    {180, 1450, 0},  {200, 1150, 0},  {210, 900, 0},  {215, 820, 0},    // left arm
    {-180, 1450, 0}, {-200, 1150, 0}, {-210, 900, 0}, {-215, 820, 0},   // right arm
    {100, 950, 0},   {110, 520, 0},   {110, 90, 0},   {110, 20, 150},   // left leg
    {-100, 950, 0},  {-110, 520, 0},  {-110, 90, 0},  {-110, 20, 150},  // right leg
};
constexpr int kRightHand = 11;
constexpr int kRightElbow = 9;
constexpr int kRightWrist = 10;
constexpr int kLeftToe = 15;

// `frames` frames of the pose at x offset `x0` mm (+0.04 mm so rounding to 0.1 mm shows), with
// the right arm swinging out sideways by 3° a frame when `wave` (frame 30: 90°, straight out).
MotionClip person(double x0, Eigen::Index frames, bool wave) {
  MotionClip clip;
  for (const auto name : body_vertex_names()) clip.point_names.emplace_back(name);
  clip.fps = 30.0;
  clip.positions_mm.resize(frames, 3 * kBodyVertexCount);
  const double pi = std::acos(-1.0);
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int v = 0; v < kBodyVertexCount; ++v) {
      double x = kPose[v][0], y = kPose[v][1];
      if (wave && (v == kRightElbow || v == kRightWrist || v == kRightHand)) {
        const double reach = 1450.0 - kPose[v][1];  // distance below the shoulder
        const double angle = 3.0 * static_cast<double>(f) * pi / 180.0;
        x = -180.0 - reach * std::sin(angle);
        y = 1450.0 - reach * std::cos(angle);
      }
      clip.positions_mm(f, 3 * v) = x + x0 + 0.04;
      clip.positions_mm(f, 3 * v + 1) = y;
      clip.positions_mm(f, 3 * v + 2) = kPose[v][2];
    }
  }
  return clip;
}

// The JSON text the page defines as DUET_DATA.
std::string page_data_text(const std::string& html) {
  const std::string start = "const DUET_DATA = ";
  const auto begin = html.find(start);
  EXPECT_NE(begin, std::string::npos);
  const auto end = html.find(";\n</script>", begin);
  EXPECT_NE(end, std::string::npos);
  return html.substr(begin + start.size(), end - begin - start.size());
}

class ViewCli : public ::testing::Test {
 protected:
  void SetUp() override {
    write_pose_csv(dir_ / "a.csv", person(-500.0, 40, true));
    MotionClip b = person(500.0, 36, false);
    for (int c = 0; c < 3; ++c) b.positions_mm(5, 3 * kLeftToe + c) = std::nan("");
    write_pose_csv(dir_ / "b.csv", b);
    // What `duet eval respond --plot` writes: frame, then <decoder>_mm columns.
    std::string errors = "frame,standard_mm,windowed_mm\n";
    for (int f = 0; f < 36; ++f)
      errors += std::to_string(f) + "," + std::to_string(100 + f) + ".456," +
                (f == 3 ? std::string("nan") : std::to_string(200 - f)) + "\n";
    write_text(dir_ / "errors.csv", errors);
  }
  std::string files(const std::string& extra = "") const {
    std::string text = "--a ";
    text += quoted(dir_ / "a.csv");
    text += " --b ";
    text += quoted(dir_ / "b.csv");
    text += " --errors ";
    text += quoted(dir_ / "errors.csv");
    text += " ";
    text += extra;
    return text;
  }
  TempDir dir_;
};

TEST_F(ViewCli, WritesOneSelfContainedPageWithTheScene) {
  const fs::path page = dir_ / "view.html";
  std::string output;
  ASSERT_EQ(run_command(
                duet_command({"view", files(), "--title 'Two people' --json --out", quoted(page)}),
                &output),
            0)
      << output;
  // run_command merges standard error (the warning about the lengths) in front of the JSON.
  const auto json_start = output.rfind("\n{");
  ASSERT_NE(json_start, std::string::npos) << output;
  EXPECT_THAT(output, HasSubstr("duet: warning: the clips differ in length"));
  const auto report = nlohmann::json::parse(output.substr(json_start + 1));
  EXPECT_EQ(report["frames"], 36);  // the shorter of 40 and 36
  EXPECT_EQ(report["fps"], 30.0);
  EXPECT_EQ(report["people"][0]["bones"], 17);  // 16 body segments + the hip line
  EXPECT_EQ(report["errors"], nlohmann::json({"standard", "windowed"}));
  ASSERT_EQ(report["notes"].size(), 1u);
  EXPECT_THAT(report["notes"][0].get<std::string>(), HasSubstr("first 36"));

  const std::string html = read_text(page);
  EXPECT_EQ(report["bytes"], html.size());
  // Self-contained: no script, stylesheet, image or link that leaves the file.
  EXPECT_FALSE(std::regex_search(
      html, std::regex(R"((src|href)\s*=\s*["']?\s*(https?:)?//)", std::regex::icase)));
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_THAT(html, HasSubstr("<title>Two people</title>"));
  EXPECT_THAT(html, HasSubstr("OrbitControls"));  // three.js's addon is bundled in

  const std::string data_text = page_data_text(html);
  EXPECT_EQ(data_text.find("NaN"), std::string::npos);  // JSON has no NaN: missing is null
  EXPECT_EQ(data_text.find("nan"), std::string::npos);
  const nlohmann::json data = nlohmann::json::parse(data_text);
  EXPECT_EQ(data["title"], "Two people");
  EXPECT_EQ(data["frames"], 36);
  EXPECT_THAT(data["note"].get<std::string>(), HasSubstr("A (real) 40, B (generated) 36"));
  ASSERT_EQ(data["people"].size(), 2u);
  const auto& a = data["people"][0];
  const auto& b = data["people"][1];
  EXPECT_EQ(a["name"], "A (real)");
  EXPECT_EQ(b["name"], "B (generated)");
  EXPECT_EQ(a["colour"], "#2f6fd0");
  EXPECT_EQ(a["points"][0], "head_top");
  EXPECT_EQ(a["frames"].size(), 36u);
  EXPECT_EQ(b["frames"].size(), 36u);
  ASSERT_EQ(a["frames"][0].size(), 60u);
  // Head top of A: x = -500 + 0.04 → -500 at 0.1 mm; of B: 500.04 → 500.
  EXPECT_EQ(a["frames"][0][0], -500.0);
  EXPECT_EQ(a["frames"][0][1], 1750.0);
  EXPECT_EQ(b["frames"][0][0], 500.0);
  // A's right hand at frame 30 (90°): x = -500.04 … = -180 - 630 - 500 + 0.04 = -1309.96 → -1310,
  // y = 1450 - 630·cos 90° = 1450 (to 0.1 mm).
  EXPECT_DOUBLE_EQ(a["frames"][30][3 * kRightHand].get<double>(), -1310.0);
  EXPECT_DOUBLE_EQ(a["frames"][30][3 * kRightHand + 1].get<double>(), 1450.0);
  // Frame 10 (30°): x = -680 - 630·sin 30° + 0.04 = -994.96 → -995; y = 1450 - 630·cos 30°
  // = 904.40399… → 904.4.
  EXPECT_DOUBLE_EQ(a["frames"][10][3 * kRightHand].get<double>(), -995.0);
  EXPECT_DOUBLE_EQ(a["frames"][10][3 * kRightHand + 1].get<double>(), 904.4);
  // B's missing left toe at frame 5 is null, x, y and z.
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(b["frames"][5][3 * kLeftToe + c].is_null());
  EXPECT_EQ(b["frames"][6][3 * kLeftToe], 610.0);  // 500 + 110 + 0.04
  // Bones: the body model's first segment (neck → head top), and the hip line last.
  ASSERT_EQ(a["bones"].size(), 17u);
  EXPECT_EQ(a["bones"][0], nlohmann::json({1, 0}));
  EXPECT_EQ(a["bones"][16], nlohmann::json({12, 16}));
  // Errors: "_mm" dropped from the names, 0.01 mm, nan → null.
  const auto& series = data["errors"]["series"];
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0]["name"], "standard");
  EXPECT_EQ(series[0]["values"].size(), 36u);
  EXPECT_DOUBLE_EQ(series[0]["values"][7].get<double>(), 107.46);
  EXPECT_TRUE(series[1]["values"][3].is_null());
  EXPECT_EQ(series[1]["values"][4], 196.0);
}

TEST_F(ViewCli, BonesComeFromTheSkeletonOrHhiJoints) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  DUET_REQUIRE_DATA("hhi/shaking/pair_1_rec_0_user_1.txt");
  std::string output;
  // A BVH skeleton is a tree: every joint but the root (End Sites included) has one parent
  // link, so the bones are one fewer than the points. 120 fps resampled to 30.
  ASSERT_EQ(run_command(duet_command({"view --a", quoted(data_dir() / "cmu/18_01.bvh"), "--b",
                                      quoted(data_dir() / "cmu/19_01.bvh"),
                                      "--unit cmu --drop-first 1 --fps 30 --json --out",
                                      quoted(dir_ / "cmu.html")}),
                        &output),
            0)
      << output;
  auto report = nlohmann::json::parse(output.substr(output.rfind("\n{") + 1));
  for (const auto& person : report["people"])
    EXPECT_EQ(person["bones"].get<int>() + 1, person["points"].get<int>());
  EXPECT_EQ(report["fps"], 30.0);
  // hhi's 8 joints: torso–head, torso–shoulders, two arms of two links each.
  const fs::path hhi = data_dir() / "hhi/shaking";
  ASSERT_EQ(run_command(duet_command({"view --a", quoted(hhi / "pair_1_rec_0_user_1.txt"), "--b",
                                      quoted(hhi / "pair_1_rec_0_user_2.txt"), "--json --out",
                                      quoted(dir_ / "hhi.html")}),
                        &output),
            0)
      << output;
  report = nlohmann::json::parse(output.substr(output.rfind("\n{") + 1));
  EXPECT_EQ(report["people"][0]["bones"], 7);
  EXPECT_EQ(report["people"][0]["points"], 8);
  // --body maps them to 9 of the body model's vertices (head top, neck, chest, shoulders,
  // elbows, wrists: builtin "hhi" mapping) and the 7 segments among them: head, upper torso,
  // shoulder line, two upper arms, two forearms.
  ASSERT_EQ(run_command(duet_command({"view --body --a", quoted(hhi / "pair_1_rec_0_user_1.txt"),
                                      "--b", quoted(hhi / "pair_1_rec_0_user_2.txt"),
                                      "--json --out", quoted(dir_ / "hhi.html")}),
                        &output),
            0)
      << output;
  report = nlohmann::json::parse(output.substr(output.rfind("\n{") + 1));
  EXPECT_EQ(report["people"][0]["points"], 9);
  EXPECT_EQ(report["people"][0]["bones"], 7);
}

TEST_F(ViewCli, DrawsBothFiguresAndScrubsInChromium) {
  if (!browser_available())
    GTEST_SKIP() << "no headless browser here (node, the build's playwright-core and "
                    "/usr/bin/chromium are needed)";
  const fs::path page = dir_ / "view.html";
  std::string output;
  ASSERT_EQ(run_command(duet_command({"view", files(), "--out", quoted(page), "2>&1"}), &output), 0)
      << output;
  // Person 0's right hand moves from beside the hip (frame 0) to arm's length (frame 30).
  const std::string args = quoted(page) + " 0 " + std::to_string(kRightHand) + " 30";
  const int status = run_browser_check("viewer_check.cjs", args, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_THAT(output, HasSubstr("browser check passed"));
}

TEST_F(ViewCli, BadOptionsAreListedAndNothingIsWritten) {
  const fs::path page = dir_ / "view.html";
  std::string output;
  EXPECT_EQ(run_command(duet_command({"view", files("--fps -2 --a-colour red --drop-first -1"),
                                      "--out", quoted(page), "2>&1"}),
                        &output),
            2);
  EXPECT_THAT(output, HasSubstr("--fps must be > 0, got -2"));
  EXPECT_THAT(output, HasSubstr("--a-colour wants #rrggbb, got 'red'"));
  EXPECT_THAT(output, HasSubstr("--drop-first"));
  EXPECT_FALSE(fs::exists(page));
}

TEST_F(ViewCli, BrokenErrorCsvNamesFileAndLineAndWritesNothing) {
  const fs::path page = dir_ / "view.html";
  std::string output;
  write_text(dir_ / "errors.csv", "frame,standard_mm\n0,1.5\n1,2.5,7\n");
  EXPECT_EQ(run_command(duet_command({"view", files(), "--out", quoted(page), "2>&1"}), &output),
            3);
  EXPECT_THAT(output, HasSubstr("errors.csv:3: expected 2 comma-separated fields"));
  EXPECT_FALSE(fs::exists(page));

  write_text(dir_ / "errors.csv", "frame,standard_mm\n0,1.5\n1,fast\n");
  EXPECT_EQ(run_command(duet_command({"view", files(), "--out", quoted(page), "2>&1"}), &output),
            3);
  EXPECT_THAT(output, HasSubstr("errors.csv:3: expected a number (or nan) in column 2 "
                                "('standard_mm'), got 'fast'"));
  write_text(dir_ / "errors.csv", "frame,standard_mm\n0,1.5\n2,2.5\n");
  EXPECT_EQ(run_command(duet_command({"view", files(), "--out", quoted(page), "2>&1"}), &output),
            3);
  EXPECT_THAT(output, HasSubstr("errors.csv:3: expected frame number 1"));
  EXPECT_FALSE(fs::exists(page));
}

TEST_F(ViewCli, UnreadableMotionExitsThreeAndWritesNothing) {
  const fs::path page = dir_ / "view.html";
  write_text(dir_ / "b.csv", "frame,time_s,head_x,head_y,head_z\n0,0,1,2\n");
  std::string output;
  EXPECT_EQ(run_command(duet_command({"view", files(), "--out", quoted(page), "2>&1"}), &output),
            3);
  EXPECT_THAT(output, HasSubstr("b.csv:2"));
  EXPECT_FALSE(fs::exists(page));
  // Nothing but the inputs is left in the folder: no temporary page either.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_.path())) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 3);
}

}  // namespace
}  // namespace duet::test
