// The hhi recordings: every file loads with the README's layout, the two cut files fail
// strictly with their line and load leniently, annotation.txt gives the leaders.
#include "duet/io/hhi.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet::hhi {
namespace {

std::filesystem::path root() { return test::data_dir() / "hhi"; }

// The two files README says end in a cut line, and what the files actually hold there
// (counted with awk: user 1's last line has 22 fields, user 2's has 20).
const std::map<std::string, std::pair<std::int64_t, int>> kCutFiles = {
    {"shaking/pair_0_rec_1_user_1.txt", {45, 22}},
    {"shaking/pair_0_rec_1_user_2.txt", {46, 20}},
};

bool is_cut(const std::filesystem::path& p) {
  return kCutFiles.count(p.parent_path().filename().string() + "/" + p.filename().string()) > 0;
}

TEST(Hhi, ListsEveryRecordingOfTheReadme) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  const auto recordings = list_recordings(root());
  // shaking, waving: pairs 0–4; rocket, parachute: pairs 1–4; two recordings each.
  ASSERT_EQ(recordings.size(), 2u * (5 + 5 + 4 + 4));
  std::map<std::string, std::set<int>> pairs;
  for (const auto& r : recordings) {
    pairs[r.action].insert(r.pair);
    EXPECT_EQ(r.annotation.has_value(), r.pair != 0) << r.action << r.pair;
  }
  EXPECT_EQ(pairs["shaking"], (std::set<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(pairs["waving"], (std::set<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(pairs["rocket"], (std::set<int>{1, 2, 3, 4}));
  EXPECT_EQ(pairs["parachute"], (std::set<int>{1, 2, 3, 4}));
}

TEST(Hhi, AnnotationsAndLeaders) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  const auto annotations = read_annotations(root() / "annotation.txt");
  ASSERT_EQ(annotations.size(), 32u);
  for (const auto& a : annotations) EXPECT_NE(a.pair, 0);
  // First and last lines of the file: "w 1 0 29 270 0" and "p 4 1 20 234 1".
  EXPECT_EQ(annotations.front().action, "waving");
  EXPECT_EQ(annotations.front().start_frame, 29);
  EXPECT_EQ(annotations.front().stop_frame, 270);
  EXPECT_EQ(annotations.front().leader_user, 1);
  EXPECT_EQ(annotations.back().action, "parachute");
  EXPECT_EQ(annotations.back().leader_user, 2);
}

TEST(Hhi, AnnotationErrorsNameTheLine) {
  EXPECT_THROW(parse_annotations("w 1 0 29 270 0\nq 1 0 1 2 0\n", "a.txt"), ParseError);
  try {
    parse_annotations("w 1 0 29 270 0\nw 1 0 29 270\n", "a.txt");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 2);
  }
  EXPECT_THROW(parse_annotations("w 1 0 300 270 0\n", "a.txt"), ParseError);
  EXPECT_THROW(parse_annotations("w 1 0 29 270 2\n", "a.txt"), ParseError);
}

TEST(Hhi, LeaderBecomesA) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  for (const auto& r : list_recordings(root())) {
    if (r.action != "waving" || r.pair != 1) continue;
    // "w 1 0 … 0" → user 1 leads; "w 1 1 … 1" → user 2 leads.
    std::vector<std::string> warnings;
    const Pair pair = read_pair(r, {}, warnings);
    std::vector<std::string> w2;
    const MotionClip leader = read_user(r.user_files[r.recording == 0 ? 0 : 1], {}, w2);
    EXPECT_EQ(pair.leader_user, r.recording == 0 ? 1 : 2);
    EXPECT_EQ(pair.a.positions_mm, leader.positions_mm);
  }
}

class HhiFile : public ::testing::TestWithParam<std::string> {};

TEST_P(HhiFile, LoadsWithEightJointsAtAbout30Fps) {
  const std::filesystem::path path = root() / GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found: " << path;
  ReadOptions options;
  std::vector<std::string> warnings;
  if (is_cut(path)) {
    const auto [line, fields] = kCutFiles.at(GetParam());
    try {
      read_user(path, options, warnings);
      FAIL() << "cut file read strictly: " << path;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.where().line, line);
      EXPECT_TRUE(e.lenient_could_read());
      const std::string what = e.what();
      EXPECT_NE(what.find(path.filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find(fmt::format("expected 26 fields, got {}", fields)), std::string::npos)
          << what;
    }
    options.lenient = true;
  }
  const MotionClip clip = read_user(path, options, warnings);
  EXPECT_EQ(clip.point_names, joint_names());
  EXPECT_GT(clip.frames(), 40);
  // Median dt is ≈ 0.033 s; 27–33 fps allows for the sensor's ±10 % jitter in the median.
  EXPECT_NEAR(clip.fps, 30.0, 3.0) << path;
  EXPECT_TRUE(clip.positions_mm.allFinite());
  // Millimetres: people stand 1–3 m from the sensor.
  EXPECT_GT(clip.positions_mm.col(2).mean(), 1000.0);
  EXPECT_LT(clip.positions_mm.col(2).mean(), 3000.0);
}

std::vector<std::string> all_files() {
  std::vector<std::string> files;
  for (const char* action : {"shaking", "waving", "rocket", "parachute"}) {
    const int first_pair =
        std::string(action) == "shaking" || std::string(action) == "waving" ? 0 : 1;
    for (int p = first_pair; p <= 4; ++p) {
      for (int r = 0; r < 2; ++r) {
        for (int u = 1; u <= 2; ++u)
          files.push_back(fmt::format("{}/pair_{}_rec_{}_user_{}.txt", action, p, r, u));
      }
    }
  }
  return files;
}
INSTANTIATE_TEST_SUITE_P(Every, HhiFile, ::testing::ValuesIn(all_files()),
                         [](const auto& test_info) {
                           std::string name = test_info.param;
                           for (char& c : name)
                             if (c == '/' || c == '.') c = '_';
                           return name;
                         });

TEST(Hhi, UsersOfARecordingHaveEqualFrameCounts) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  ReadOptions lenient;
  lenient.lenient = true;
  for (const auto& r : list_recordings(root())) {
    std::vector<std::string> warnings;
    if (is_cut(r.user_files[0])) {
      // After dropping the cut lines user 1 has 44 frames, user 2 45: strict pairing refuses.
      EXPECT_THROW(read_pair(r, {}, warnings), ParseError);
      const Pair pair = read_pair(r, lenient, warnings);
      EXPECT_EQ(pair.a.frames(), 44);
      EXPECT_EQ(pair.b.frames(), 44);
      continue;
    }
    const Pair pair = read_pair(r, {}, warnings);
    EXPECT_EQ(pair.a.frames(), pair.b.frames()) << r.action << " " << r.pair << " " << r.recording;
  }
}

}  // namespace
}  // namespace duet::hhi
