// `duet train dual`, `duet respond` and `duet eval respond` run as a user would, on the real
// pairs: a CMU handshake model (its BVH T-pose dropped), an hhi handshake model,
// every decoder writing B's points for every input frame, streaming equal to batch, bad inputs
// refused with a clear message and no output, and the evaluation's JSON contract.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "duet/io/clip_ops.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/motion_file.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using test::data_dir;
using test::duet;
using test::duet_binary;
using test::quoted;
using test::read_text;
using test::run_command;
using test::run_json;
using test::TempDir;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  for (const auto& line : text_table::split_lines(text)) lines.emplace_back(line.text);
  return lines;
}

// The leader's and the follower's files of one hhi recording.
std::pair<std::filesystem::path, std::filesystem::path> hhi_files(const std::string& action,
                                                                  int pair, int recording) {
  for (const auto& r : hhi::list_recordings(data_dir() / "hhi")) {
    if (r.action == action && r.pair == pair && r.recording == recording) {
      const int leader = r.leader_user();
      return {r.user_files[static_cast<std::size_t>(leader - 1)],
              r.user_files[static_cast<std::size_t>(2 - leader)]};
    }
  }
  ADD_FAILURE() << "no hhi recording " << action << " " << pair << " " << recording;
  return {};
}

TEST(TrainDualCli, TrainsOnTheCmuHandshakeWithTheTposeDropped) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  const auto cmu = data_dir() / "cmu";
  nlohmann::json summary;
  ASSERT_EQ(
      run_json("train dual --pair " + quoted(cmu / "18_01.bvh") + " " + quoted(cmu / "19_01.bvh") +
                   " --drop-first 1 --unit cmu --states 6 --iterations 20 --seed 2 --out " +
                   quoted(dir / "cmu.duet") + " --json",
               summary),
      0);
  for (const char* key : {"dims", "energy", "states", "iterations", "log_likelihood", "frame"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["states"], 6);
  EXPECT_GE(summary["energy"].get<double>(), 0.9);
  // 303 capture frames at 120 fps resampled to 30 fps: frames 0, 4, …, 300 → 76.
  EXPECT_EQ(summary["frames"], 76);
  const auto history = summary["log_likelihood"].get<std::vector<double>>();
  ASSERT_GE(history.size(), 2u);
  // Baum–Welch never decreases the likelihood; 1e-9 relative covers summation rounding.
  for (std::size_t i = 1; i < history.size(); ++i)
    EXPECT_GE(history[i], history[i - 1] - 1e-9 * std::abs(history[i - 1])) << i;
  EXPECT_TRUE(std::filesystem::exists(dir / "cmu.duet"));
}

// One hhi handshake model (pairs 1–3) and a held-out A of pair 4 as pose CSV at the model's
// 30 fps, shared by the respond tests.
class RespondCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(data_dir() / "hhi" / "annotation.txt")) return;
    dir_ = new TempDir();
    std::string pairs;
    for (int pair = 1; pair <= 3; ++pair) {
      for (int rec = 0; rec <= 1; ++rec) {
        const auto [a, b] = hhi_files("shaking", pair, rec);
        pairs += " --pair " + quoted(a) + " " + quoted(b);
      }
    }
    std::string output;
    train_status_ = run_command(
        duet() + " train dual" + pairs + " --states 10 --seed 1 --out " + quoted(model()), &output);
    train_output_ = output;
    std::vector<std::string> warnings;
    const MotionClip a =
        resample(hhi::read_user(hhi_files("shaking", 4, 0).first, {}, warnings), 30.0);
    input_frames_ = a.frames();
    write_pose_csv(input(), a);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    DUET_REQUIRE_DATA("hhi/annotation.txt");
    ASSERT_EQ(train_status_, 0) << train_output_;
  }
  static std::filesystem::path model() { return dir_->path() / "hhi.duet"; }
  static std::filesystem::path input() { return dir_->path() / "a.csv"; }
  static TempDir* dir_;
  static int train_status_;
  static std::string train_output_;
  static Eigen::Index input_frames_;
};
TempDir* RespondCli::dir_ = nullptr;
int RespondCli::train_status_ = -1;
std::string RespondCli::train_output_;
Eigen::Index RespondCli::input_frames_ = 0;

class RespondDecoder : public RespondCli, public ::testing::WithParamInterface<std::string> {};

TEST_P(RespondDecoder, WritesBsPointsForEveryInputFrameAndStreamsTheSame) {
  TempDir out;
  const std::string common =
      " --model " + quoted(model()) + " --decoder " + GetParam() + " --trellis dp";
  nlohmann::json summary;
  ASSERT_EQ(run_json("respond" + common + " --input " + quoted(input()) + " --out " +
                         quoted(out / "b.csv") + " --json",
                     summary),
            0);
  EXPECT_EQ(summary["frames"], input_frames_);
  EXPECT_EQ(summary["decoder"], GetParam());
  for (const char* key : {"mean_latency_frames", "mean_latency_ms", "decode_us_per_frame"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_TRUE(summary["latency_frames"].contains("median"));
  EXPECT_TRUE(summary["latency_frames"].contains("max"));

  std::vector<std::string> warnings;
  const MotionClip b = read_pose_csv(out / "b.csv", {}, warnings);
  EXPECT_EQ(b.point_names, hhi::joint_names());
  EXPECT_EQ(b.frames(), input_frames_);
  EXPECT_TRUE(b.positions_mm.allFinite());

  std::string output;
  ASSERT_EQ(run_command(duet() + " respond --stream" + common + " < " + quoted(input()) + " > " +
                            quoted(out / "streamed.csv"),
                        &output),
            0)
      << output;
  // Byte for byte: the stream prints each row as the batch file does.
  EXPECT_EQ(lines_of(read_text(out / "streamed.csv")), lines_of(read_text(out / "b.csv")));
}

INSTANTIATE_TEST_SUITE_P(Decoders, RespondDecoder,
                         ::testing::Values("standard", "windowed", "online"));

// A bad input: the file to write, the command's tail and a phrase the message must contain.
struct BadInput {
  std::string name;
  std::string text;  // pose CSV content; "cmu" for the CMU BVH (other points than the model)
  std::string message;
};

class RespondBadInput : public RespondCli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(RespondBadInput, FailsClearlyAndWritesNothing) {
  const BadInput& bad = GetParam();
  TempDir out;
  std::filesystem::path a = out / "a.csv";
  if (bad.text == "cmu") {
    DUET_REQUIRE_DATA("cmu/18_01.bvh");
    a = data_dir() / "cmu" / "18_01.bvh";
  } else {
    test::write_text(a, bad.text);
  }
  std::string output;
  const int status = run_command(duet() + " respond --model " + quoted(model()) + " --input " +
                                     quoted(a) + " --decoder online --out " + quoted(out / "b.csv"),
                                 &output);
  EXPECT_NE(status, 0) << output;
  EXPECT_NE(output.find(bad.message), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(out / "b.csv"));

  if (bad.text != "cmu") {
    const int streamed = run_command(duet() + " respond --stream --model " + quoted(model()) +
                                         " < " + quoted(a) + " > " + quoted(out / "s.csv"),
                                     &output);
    EXPECT_NE(streamed, 0) << output;
  }
}

// Bad response flags are refused together, each under its flag, before anything is written.
TEST_F(RespondCli, BadResponseFlagsAreNamedByTheirFlags) {
  TempDir out;
  std::string output;
  const int status =
      run_command(duet() + " respond --model " + quoted(model()) + " --input " + quoted(input()) +
                      " --window 1 --neighbours 0 --trellis-weight"
                      " -1 --out " +
                      quoted(out / "b.csv"),
                  &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_NE(output.find("--window must be at least 2"), std::string::npos) << output;
  EXPECT_NE(output.find("--neighbours must be ≥ 1, got 0"), std::string::npos) << output;
  EXPECT_NE(output.find("--trellis-weight must be ≥ 0, got -1"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(out / "b.csv"));
}

std::string hhi_csv_with_nan() {
  std::string text = format_pose_csv_header(hhi::joint_names());
  Eigen::VectorXd pose = Eigen::VectorXd::Constant(24, 100.0);
  text += format_pose_csv_row(0, 0.0, pose);
  text += "1,0.0333333";
  for (int i = 0; i < 24; ++i) text += i == 7 ? ",nan" : ",100";
  return text + "\n";
}

INSTANTIATE_TEST_SUITE_P(Inputs, RespondBadInput,
                         ::testing::Values(BadInput{"other_points", "cmu", "has no point 'torso'"},
                                           BadInput{"empty", "", "a.csv"},
                                           BadInput{"nan", hhi_csv_with_nan(), "not finite"}),
                         [](const auto& p) { return p.param.name; });

TEST_F(RespondCli, EvalRespondReportsEveryDecoderBaselinesAndThePathCheck) {
  TempDir out;
  nlohmann::json result;
  ASSERT_EQ(run_json("eval respond --hhi " + quoted(data_dir() / "hhi") +
                         " --action shaking --leave-out-pair 4 --lenient --states 10 --plot " +
                         quoted(out / "plots") + " --json",
                     result),
            0);
  ASSERT_EQ(result["test_pairs"].size(), 2u);  // pair 4 has two recordings
  for (const auto& pair : result["test_pairs"]) {
    for (const char* d : {"standard", "windowed", "online", "online_cap2"}) {
      ASSERT_TRUE(pair["decoders"].contains(d)) << d;
      EXPECT_EQ(pair["decoders"][d]["per_frame_error_mm"].size(), pair["frames"]);
    }
    EXPECT_TRUE(pair["baselines"].contains("mean_pose"));
    EXPECT_TRUE(pair["baselines"].contains("nearest_neighbour"));
    // The online decoder emits only states every surviving path agrees on.
    EXPECT_TRUE(pair["online_path_equals_offline"].get<bool>()) << pair["name"];
  }
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "shaking_pair_4_rec_0.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "shaking_pair_4_rec_0.png"));
}

// --select: the chosen candidate is one of the grid, its score is the least, and the model
// reported is the chosen one (its dims and frame).
TEST_F(RespondCli, EvalRespondSelectReportsTheGridAndTrainsTheChosenCandidate) {
  nlohmann::json result;
  // Rocket at 10 frames/s with 3 states: small enough for the sanitizer build (16 trainings).
  ASSERT_EQ(run_json("eval respond --hhi " + quoted(data_dir() / "hhi") +
                         " --action rocket --leave-out-pair 4 --lenient --states 3 --iterations 3"
                         " --fps 10 --select --select-frames room,relative"
                         " --select-covariances diag --select-dims 2,4 --json",
                     result),
            0);
  const auto& selection = result["selection"];
  ASSERT_EQ(selection["scores"].size(), 4u);  // 2 frames × 1 covariance × 2 dims (1 heading)
  double least = 1e300;
  std::string least_name;
  for (const auto& s : selection["scores"]) {
    if (s["inner_error_mm"].get<double>() < least) {
      least = s["inner_error_mm"].get<double>();
      least_name = s["candidate"].get<std::string>();
    }
  }
  EXPECT_EQ(selection["chosen"].get<std::string>(), least_name);
  const std::string chosen = least_name;
  EXPECT_EQ(result["model"]["frame"].get<std::string>(), chosen.substr(0, chosen.find('/')));
  EXPECT_EQ(std::to_string(result["model"]["dims_a"].get<int>()),
            chosen.substr(chosen.rfind("diag/") + 5, 1));
}

TEST_F(RespondCli, EvalRespondSelectRejectsABadGridAndASingleGroup) {
  std::string output;
  EXPECT_NE(run_command(duet() + " eval respond --hhi " + quoted(data_dir() / "hhi") +
                            " --action shaking --leave-out-pair 4 --lenient --select"
                            " --select-frames room,sideways --select-dims 0,x",
                        &output),
            0);
  EXPECT_NE(output.find("--select-frames: 'sideways' is not room or relative"), std::string::npos)
      << output;
  EXPECT_NE(output.find("--select-dims"), std::string::npos) << output;
  const auto [a, b] = hhi_files("shaking", 1, 1);
  EXPECT_NE(run_command(duet() + " eval respond --lenient --split-pair " + quoted(a) + " " +
                            quoted(b) + " --select",
                        &output),
            0);
  EXPECT_NE(output.find("at least 2 groups"), std::string::npos) << output;
}

// The choice is made on the training pairs alone: other held-out data, the same choice and the
// same inner scores; the model records it and `model show` prints it.
TEST(TrainDualCli, TheChoiceIsBlindToTheHeldOutPairAndRecordedInTheModel) {
  DUET_REQUIRE_DATA("hhi/annotation.txt");
  std::string train;
  for (int pair = 1; pair <= 3; ++pair) {
    const auto [a, b] = hhi_files("rocket", pair, 0);
    train += " --train-pair " + quoted(a) + " " + quoted(b);
  }
  // A small grid: 10 frames/s, 4 states, k 1 or 10, no lag.
  const std::string grid = " --lenient --fps 10 --states 4 --iterations 5 --lag 0";
  nlohmann::json first, second;
  const auto [a4, b4] = hhi_files("rocket", 4, 0);
  const auto [a4r, b4r] = hhi_files("rocket", 4, 1);
  ASSERT_EQ(run_json("eval respond" + train + " --test-pair " + quoted(a4) + " " + quoted(b4) +
                         grid + " --json",
                     first),
            0);
  ASSERT_EQ(run_json("eval respond" + train + " --test-pair " + quoted(a4r) + " " + quoted(b4r) +
                         " --test-pair " + quoted(a4) + " " + quoted(b4) + grid + " --json",
                     second),
            0);
  ASSERT_TRUE(first["selection"].contains("chosen"));
  EXPECT_EQ(first["selection"], second["selection"]);
  EXPECT_NE(first["test_pairs"].size(), second["test_pairs"].size());
  for (const char* b : {"mean_pose", "nearest_neighbour", "knn_mean"}) {
    EXPECT_TRUE(first["mean_error_mm"].contains(b)) << b;
    for (const char* key : {"placement_mm", "pose_mm", "lag_frames", "jump_mm", "truth_jump_mm"})
      EXPECT_TRUE(first["error_split"][b].contains(key)) << b << " " << key;
  }

  TempDir dir;
  std::string pairs;
  for (int pair = 1; pair <= 3; ++pair) {
    const auto [a, b] = hhi_files("rocket", pair, 0);
    pairs += " --pair " + quoted(a) + " " + quoted(b);
  }
  nlohmann::json summary;
  ASSERT_EQ(run_json("train dual" + pairs + grid + " --out " + quoted(dir / "m.duet") + " --json",
                     summary),
            0);
  EXPECT_EQ(summary["selection"]["chosen"], summary["chosen"]);
  EXPECT_FALSE(summary["selection"]["candidates"].empty());
  std::string shown;
  ASSERT_EQ(run_command(duet() + " model show " + quoted(dir / "m.duet"), &shown), 0) << shown;
  EXPECT_NE(shown.find("chosen       " + summary["chosen"].get<std::string>()), std::string::npos)
      << shown;
  EXPECT_NE(shown.find("response"), std::string::npos) << shown;
}

}  // namespace
}  // namespace duet
