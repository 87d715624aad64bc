// `duet study` run as a user would (thesis §6.7): on a tiny dual model
// trained on two hhi handshakes, two held-out pairs give 6 clips (3 conditions each) under blind
// names, a key in key/ that maps every clip to its pair and condition exactly once, an answer
// sheet with a row a clip; the same seed gives the same key, another seed another order; bad
// options and unreadable pairs leave nothing behind.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <regex>
#include <set>

#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;
using test::data_dir;
using test::duet_binary;
using test::run_command;
using test::TempDir;

std::string shell_quoted(const fs::path& p) {
  std::string out(1, '\'');
  out += p.string();
  out += '\'';
  return out;
}
std::string duet() { return shell_quoted(duet_binary()); }

std::string hhi(const std::string& name) { return (data_dir() / "hhi/shaking" / name).string(); }
std::string pair_arg(int pair) {
  const std::string stem = "pair_" + std::to_string(pair) + "_rec_1_user_";
  std::string arg = shell_quoted(hhi(stem + "1.txt"));
  arg += ",";
  arg += shell_quoted(hhi(stem + "2.txt"));
  return arg;
}

class StudyCli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(data_dir() / "hhi/shaking/pair_4_rec_1_user_2.txt")) return;
    dir_ = new TempDir;
    std::string output;
    const int status =
        run_command(duet() + " train dual --pair " + shell_quoted(hhi("pair_1_rec_1_user_1.txt")) +
                        " " + shell_quoted(hhi("pair_1_rec_1_user_2.txt")) + " --pair " +
                        shell_quoted(hhi("pair_2_rec_1_user_1.txt")) + " " +
                        shell_quoted(hhi("pair_2_rec_1_user_2.txt")) +
                        " --states 4 --iterations 10 --seed 1 --out " + shell_quoted(model()),
                    &output);
    ASSERT_EQ(status, 0) << output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { DUET_REQUIRE_DATA("hhi/shaking/pair_4_rec_1_user_2.txt"); }

  static fs::path model() { return *dir_ / "hhi.duet"; }
  // Runs the study on held-out pairs 3 and 4, 20 frames each; returns the exit status.
  static int study(const fs::path& out, int seed, const std::string& extra = "",
                   std::string* output = nullptr) {
    std::string text;
    const int status =
        run_command(duet() + " study --model " + shell_quoted(model()) + " --pairs " + pair_arg(3) +
                        " " + pair_arg(4) + " --frames 20 --seed " + std::to_string(seed) +
                        " --out " + shell_quoted(out) + " " + extra,
                    &text);
    if (output) *output = text;
    return status;
  }
  static nlohmann::json key(const fs::path& out) {
    return nlohmann::json::parse(test::read_text(out / "key/key.json"));
  }
  static std::vector<std::pair<int, std::string>> order(const nlohmann::json& k) {
    std::vector<std::pair<int, std::string>> o;
    for (const auto& c : k["clips"]) o.emplace_back(c["pair"].get<int>(), c["condition"]);
    return o;
  }

  static TempDir* dir_;
};
TempDir* StudyCli::dir_ = nullptr;

TEST_F(StudyCli, WritesBlindClipsAKeyApartAndAnAnswerSheet) {
  const fs::path out = *dir_ / "study";
  std::string output;
  ASSERT_EQ(study(out, 7, "", &output), 0) << output;

  // Top level: the 6 clips, the sheet, the instructions, the README and the key folder only.
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(out)) names.insert(entry.path().filename());
  const std::set<std::string> expected = {
      "clip_001.mp4", "clip_002.mp4", "clip_003.mp4",     "clip_004.mp4", "clip_005.mp4",
      "clip_006.mp4", "answers.csv",  "instructions.txt", "README.txt",   "key"};
  EXPECT_EQ(names, expected);
  EXPECT_NE(test::read_text(out / "README.txt").find("KEEP THE key/ FOLDER FROM PARTICIPANTS"),
            std::string::npos);

  // The key maps every clip, and every (pair, condition) appears exactly once.
  const nlohmann::json k = key(out);
  EXPECT_EQ(k["seed"], 7);
  ASSERT_EQ(k["clips"].size(), 6u);
  std::set<std::string> clips;
  std::set<std::pair<int, std::string>> cases;
  const std::regex blind(R"(clip_\d{3}\.mp4)");
  for (const auto& c : k["clips"]) {
    const std::string clip = c["clip"];
    EXPECT_TRUE(std::regex_match(clip, blind)) << clip;  // nothing but a number
    EXPECT_TRUE(fs::exists(out / clip)) << clip;
    clips.insert(clip);
    cases.emplace(c["pair"].get<int>(), c["condition"]);
    EXPECT_EQ(c["frames"], 20);
  }
  EXPECT_EQ(clips.size(), 6u);
  const std::set<std::pair<int, std::string>> all = {{1, "original"}, {1, "standard"},
                                                     {1, "windowed"}, {2, "original"},
                                                     {2, "standard"}, {2, "windowed"}};
  EXPECT_EQ(cases, all);

  // The sheet: a header and one empty row a clip, with nothing about the conditions.
  const std::string sheet = test::read_text(out / "answers.csv");
  EXPECT_EQ(sheet.rfind("clip,what_action,looks_real,naturalness_1_5,anything_unusual\n", 0), 0u);
  for (int i = 1; i <= 6; ++i)
    EXPECT_NE(sheet.find("clip_00" + std::to_string(i) + ".mp4,,,,\n"), std::string::npos);
  for (const char* word : {"original", "standard", "windowed", "generated", "pair"})
    EXPECT_EQ(sheet.find(word), std::string::npos) << word;

  // Each clip is a readable video of 20 frames with points drawn (not all black).
  for (const auto& clip : clips) {
    cv::VideoCapture video((out / clip).string());
    ASSERT_TRUE(video.isOpened()) << clip;
    cv::Mat frame;
    int frames = 0;
    bool drawn = false;
    while (video.read(frame)) {
      ++frames;
      drawn = drawn || cv::countNonZero(frame.reshape(1)) > 0;
    }
    EXPECT_EQ(frames, 20) << clip;
    EXPECT_TRUE(drawn) << clip;
  }
}

TEST_F(StudyCli, SameSeedSameKeyOtherSeedOtherOrder) {
  ASSERT_EQ(study(*dir_ / "seed7a", 7), 0);
  ASSERT_EQ(study(*dir_ / "seed7b", 7), 0);
  ASSERT_EQ(study(*dir_ / "seed8", 8), 0);
  const auto a = order(key(*dir_ / "seed7a"));
  EXPECT_EQ(a, order(key(*dir_ / "seed7b")));
  const auto other = order(key(*dir_ / "seed8"));
  EXPECT_NE(a, other);
  // The same clips, only shuffled differently.
  EXPECT_EQ(std::multiset(a.begin(), a.end()), std::multiset(other.begin(), other.end()));
}

TEST_F(StudyCli, BadOptionsAndUnreadablePairsLeaveNothing) {
  std::string output;
  // A pair without its comma: a bad option.
  EXPECT_EQ(run_command(duet() + " study --model " + shell_quoted(model()) + " --pairs " +
                            shell_quoted(hhi("pair_3_rec_1_user_1.txt")) + " --out " +
                            shell_quoted(*dir_ / "bad1"),
                        &output),
            2);
  EXPECT_NE(output.find("A_FILE,B_FILE"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(*dir_ / "bad1"));

  // A missing B file: the error names it, and neither the folder nor a temporary is left.
  const int status = run_command(
      duet() + " study --model " + shell_quoted(model()) + " --pairs " + pair_arg(3) + " " +
          shell_quoted(hhi("pair_3_rec_1_user_1.txt")) + "," + shell_quoted(*dir_ / "missing.txt") +
          " --out " + shell_quoted(*dir_ / "bad2"),
      &output);
  EXPECT_NE(status, 0);
  EXPECT_NE(output.find("missing.txt"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(*dir_ / "bad2"));
  for (const auto& entry : fs::directory_iterator(dir_->path()))
    EXPECT_EQ(entry.path().filename().string().find(".bad2.tmp"), std::string::npos);

  // An existing, non-empty folder is kept unless --force.
  test::write_text(*dir_ / "full/keep.txt", "x");
  EXPECT_EQ(study(*dir_ / "full", 1, "", &output), 2);
  EXPECT_NE(output.find("--force"), std::string::npos) << output;
  EXPECT_TRUE(fs::exists(*dir_ / "full/keep.txt"));
}

}  // namespace
}  // namespace duet
