// `duet eval track --video` end to end on a few frames of vtest.avi: a model trained by `duet
// train hmm` at the footage's 7 frames/s, one person of pets2009-gt/gt-dev.txt tracked for 4
// frames; the JSON, the per-frame CSV and the overlay checked; bad command lines refused with
// the right exit status and a message that says what to do.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

namespace duet::test {
namespace {

namespace fs = std::filesystem;

class EvalTrackVideoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* needed : {"video/vtest.avi", "pets2009-gt/gt-dev.txt",
                               "calib/pets2009_view001/View_001.xml", "cmu/18_01.bvh"})
      if (!fs::exists(data_dir() / needed)) GTEST_SKIP() << "real data not found: " << needed;
    video_ = data_dir() / "video/vtest.avi";
    camera_ = data_dir() / "calib/pets2009_view001/View_001.xml";
    truth_ = data_dir() / "pets2009-gt/gt-dev.txt";
  }
  // A small model at 7 frames/s (the command warns when the rates differ).
  fs::path model() {
    const fs::path path = dir_ / "model.json";
    if (!fs::exists(path)) {
      std::string output;
      const int status = run_command(
          duet_command(fmt::format("train hmm --input {} {} --unit cmu --frame body --states 6 "
                                   "--energy 0.9 --iterations 10 --fps 7 --out {}",
                                   quoted(data_dir() / "cmu/18_01.bvh"),
                                   quoted(data_dir() / "cmu/19_01.bvh"), quoted(path))),
          &output);
      EXPECT_EQ(status, 0) << output;
    }
    return path;
  }
  std::string base() const {
    return fmt::format("eval track --video {} --camera {} --truth {}", quoted(video_),
                       quoted(camera_), quoted(truth_));
  }
  TempDir dir_;
  fs::path video_, camera_, truth_;
};

TEST_F(EvalTrackVideoCli, OnePersonFourFramesGivesJsonCsvAndOverlay) {
  std::string output;
  const int status = run_command(
      stdout_only(duet_command(fmt::format(
          "{} --model {} --persons 15 --frames 4 --layers 4 "
          "--particles 64 --threads 2 --csv {} --overlay {} --json",
          base(), quoted(model()), quoted(dir_ / "rows.csv"), quoted(dir_ / "overlay.avi")))),
      &output);
  ASSERT_EQ(status, 0) << output;
  const nlohmann::json json = nlohmann::json::parse(output);
  EXPECT_EQ(json.at("fps").get<double>(), 7.0);  // seqinfo.ini beside gt-dev.txt, not the header
  EXPECT_EQ(json.at("fps_source"), "truth");
  EXPECT_EQ(json.at("follow").get<double>(), 0.35);
  ASSERT_EQ(json.at("persons").size(), 1u);
  const nlohmann::json& p = json.at("persons")[0];
  EXPECT_EQ(p.at("id"), 15);
  EXPECT_EQ(p.at("first_frame"), 1);
  EXPECT_EQ(p.at("last_frame"), 4);
  EXPECT_EQ(p.at("frames"), 4);
  // Person 15 stands in the open on the left: four frames from the first box cannot have lost
  // them. 1.5 m is the "off" line; the mean must be well inside it.
  EXPECT_LT(p.at("mean_ground_error_m").get<double>(), 1.0);
  EXPECT_EQ(p.at("frames_off"), 0);
  EXPECT_GT(p.at("mean_iou").get<double>(), 0.2);
  EXPECT_EQ(json.at("mean_ground_error_m").get<double>(),
            p.at("mean_ground_error_m").get<double>());

  const std::string csv = read_text(dir_ / "rows.csv");
  std::istringstream lines(csv);
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(lines, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u) << csv;
  EXPECT_TRUE(rows[0].starts_with("person,frame,time_s,scored,ground_error_m,iou,")) << rows[0];
  EXPECT_TRUE(rows[1].starts_with("15,1,0.0000,1,")) << rows[1];
  EXPECT_TRUE(rows[4].starts_with("15,4,0.4286,1,")) << rows[4];  // frame 4 at 7 fps: 3/7 s
  EXPECT_TRUE(fs::exists(dir_ / "overlay.avi"));
  EXPECT_GT(fs::file_size(dir_ / "overlay.avi"), 1000u);
}

TEST_F(EvalTrackVideoCli, BadCommandLinesSayWhatIsWrong) {
  std::string output;
  // No model: exit 2, and how to train one at the footage's rate.
  EXPECT_EQ(run_command(duet_command(base() + " --persons 15 --frames 2"), &output), 2) << output;
  EXPECT_NE(output.find("--model is required"), std::string::npos) << output;
  EXPECT_NE(output.find("--fps 7"), std::string::npos) << output;
  // A synthetic-mode flag with --video.
  EXPECT_EQ(run_command(duet_command(base() + " --model m.json --noise 0.1"), &output), 2)
      << output;
  EXPECT_NE(output.find("--noise is for synthetic frames"), std::string::npos) << output;
  // Neither mode.
  EXPECT_EQ(run_command(duet_command("eval track --model m.json"), &output), 2) << output;
  EXPECT_NE(output.find("give --motion"), std::string::npos) << output;
  // A broken truth file: exit 3, naming the file and the line.
  write_text(dir_ / "gt.txt",
             "1,15,258,219,32.9,88.7,1,-11.3,-5.6,0\n2,15,263,218,0,88.5,1,0,0,0\n");
  EXPECT_EQ(
      run_command(duet_command(fmt::format(
                      "eval track --video {} --camera {} --truth {} --model {} --frames 2",
                      quoted(video_), quoted(camera_), quoted(dir_ / "gt.txt"), quoted(model()))),
                  &output),
      3)
      << output;
  EXPECT_NE(output.find("gt.txt:2:"), std::string::npos) << output;
  EXPECT_NE(output.find("positive size"), std::string::npos) << output;
  // A person the truth lacks.
  EXPECT_EQ(
      run_command(duet_command(base() + " --model " + quoted(model()) + " --persons 4"), &output),
      2)
      << output;
  EXPECT_NE(output.find("person 4 is not in the truth"), std::string::npos) << output;
}

}  // namespace
}  // namespace duet::test
