// `duet train hmm`, `duet score` and `duet model show` run as a user would, on the CMU
// handshake trials (the acceptance checks): JSON keys, ≥ 90 % energy, monotone history, scoring
// another trial, every parameter in `model show --json`, and no output left by a bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace duet {
namespace {

using test::data_dir;
using test::duet_binary;
using test::quoted;
using test::run_command;
using test::run_json;
using test::TempDir;

TEST(TrainHmmCli, TrainsScoresAndShowsTheHandshakeModel) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  DUET_REQUIRE_DATA("cmu/22_14.bvh");
  TempDir dir;
  const auto cmu = data_dir() / "cmu";
  nlohmann::json summary;
  ASSERT_EQ(run_json("train hmm --input " + quoted(cmu / "18_01.bvh") + " " +
                         quoted(cmu / "19_01.bvh") + " --states 8 --iterations 30 --seed 3 --out " +
                         quoted(dir / "m.duet") + " --json",
                     summary),
            0);
  for (const char* key : {"dims", "energy", "states", "iterations", "log_likelihood"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_GE(summary["energy"].get<double>(), 0.9);
  EXPECT_EQ(summary["states"].get<int>(), 8);
  const auto history = summary["log_likelihood"].get<std::vector<double>>();
  ASSERT_GE(history.size(), 2u);
  // Baum–Welch is monotone; 1e-9 relative covers rounding of sums over ~600 frames. (A
  // re-seeding may break it; it is reported in events, and none is expected here.)
  EXPECT_TRUE(summary["events"].empty()) << summary["events"].dump();
  for (std::size_t i = 1; i < history.size(); ++i) {
    EXPECT_GE(history[i], history[i - 1] - 1e-9 * std::abs(history[i - 1])) << i;
  }

  nlohmann::json scored;
  ASSERT_EQ(run_json("score --model " + quoted(dir / "m.duet") + " --input " +
                         quoted(cmu / "22_14.bvh") + " --json",
                     scored),
            0);
  const auto& result = scored["inputs"][0];
  const long frames = result["frames"].get<long>();
  EXPECT_GT(frames, 0);
  EXPECT_EQ(result["viterbi"]["states"].size(), static_cast<std::size_t>(frames));
  EXPECT_EQ(result["frame_log_likelihood"].size(), static_cast<std::size_t>(frames));
  EXPECT_TRUE(std::isfinite(result["log_likelihood"].get<double>()));

  nlohmann::json shown;
  ASSERT_EQ(run_json("model show " + quoted(dir / "m.duet") + " --json", shown), 0);
  EXPECT_EQ(shown["kind"], "hmm");
  for (const char* key : {"mean", "basis", "eigenvalues"}) {
    EXPECT_TRUE(shown["eigenspace"].contains(key)) << key;
  }
  for (const char* key : {"initial", "transition", "means", "covariances"}) {
    EXPECT_TRUE(shown["hmm"].contains(key)) << key;
  }
  EXPECT_EQ(shown["eigenspace"]["dims"], summary["dims"]);
}

// Inputs of two skeletons (CMU and Bandai Namco BVH) pool the body model's vertices, with no
// flags: each file's unit is inferred, CMU's T-pose is dropped and nothing of the Bandai take
// (which has none), and the model's points are the 20 vertices. --vertices asks for the same
// from CMU alone.
TEST(TrainHmmCli, PoolsTheVerticesOfInputsWithDifferentSkeletons) {
  const std::string take = "bandai/dataset-1/dataset-1_walk_normal_001.bvh";
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  DUET_REQUIRE_DATA(take);
  TempDir dir;
  nlohmann::json summary;
  ASSERT_EQ(run_json("train hmm --input " + quoted(data_dir() / "cmu" / "18_01.bvh") + " " +
                         quoted(data_dir() / take) + " --states 4 --iterations 5 --out " +
                         quoted(dir / "m.json") + " --json",
                     summary),
            0);
  EXPECT_EQ(summary["input_dims"], 60);
  EXPECT_EQ(summary["drop_first"], nlohmann::json::array({1, 0}));
  nlohmann::json shown;
  ASSERT_EQ(run_json("model show " + quoted(dir / "m.json") + " --json", shown), 0);
  ASSERT_EQ(shown["points"].size(), 20u);
  EXPECT_EQ(shown["points"][0], "head_top");
  EXPECT_EQ(shown["points"][19], "right_toe");

  ASSERT_EQ(run_json("train hmm --input " + quoted(data_dir() / "cmu" / "18_01.bvh") +
                         " --vertices --states 4 --iterations 5 --out " + quoted(dir / "v.json") +
                         " --json",
                     summary),
            0);
  EXPECT_EQ(summary["input_dims"], 60);
}

// A folder stands for the motion files in it: the 174 takes of Bandai dataset 1 (its labels,
// notes and cfg/ are left alone), 31,914 frames (README).
TEST(TrainHmmCli, AFolderInputIsItsMotionFiles) {
  DUET_REQUIRE_DATA("bandai/dataset-1");
  TempDir dir;
  nlohmann::json summary;
  ASSERT_EQ(run_json("train hmm --input " + quoted(data_dir() / "bandai" / "dataset-1") +
                         " --vertices --states 2 --iterations 2 --out " + quoted(dir / "m.json") +
                         " --json",
                     summary),
            0);
  EXPECT_EQ(summary["inputs"].size(), 174u);
  EXPECT_EQ(summary["frames"], 31914);
  EXPECT_EQ(summary["drop_first"], 0);
}

// Every CMU BVH file starts with an added T-pose. Without --drop-first it is found and dropped
// with a warning naming the file, so the model is the one --drop-first 1 trains, byte for
// byte; --keep-rest-pose (or an explicit --drop-first 0) keeps it and trains another model.
TEST(TrainHmmCli, AnAddedRestPoseIsDroppedAsDropFirstOneWould) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  std::string inputs;
  for (const char* trial :
       {"18_01", "19_01", "18_04", "19_04", "18_06", "19_06", "20_04", "21_04", "22_14", "23_14"}) {
    inputs += ' ';
    inputs += quoted(data_dir() / "cmu" / (std::string(trial) + ".bvh"));
  }
  const auto train = [&](const std::string& name, const std::string& flags, std::string* err) {
    const auto log = dir / (name + ".log");
    // Appended: GCC 12 warns falsely (-Wrestrict) on "(" + string + ….
    std::string command(1, '(');
    command += test::duet_command("train hmm --unit cmu --input" + inputs +
                                  " --states 6 --iterations 8 --seed 5 --out " +
                                  quoted(dir / (name + ".duet")) + " " + flags);
    command += " 2>";
    command += quoted(log);
    command += ')';
    const int status = run_command(command);
    if (err != nullptr) *err = test::read_text(log);
    return status;
  };
  std::string warnings;
  ASSERT_EQ(train("found", "", &warnings), 0) << warnings;
  ASSERT_EQ(train("dropped", "--drop-first 1", nullptr), 0);
  ASSERT_EQ(train("kept", "--keep-rest-pose", nullptr), 0);
  ASSERT_EQ(train("zero", "--drop-first 0", nullptr), 0);
  const std::string found = test::read_text(dir / "found.duet");
  EXPECT_EQ(found, test::read_text(dir / "dropped.duet"));
  EXPECT_NE(found, test::read_text(dir / "kept.duet"));
  EXPECT_EQ(test::read_text(dir / "kept.duet"), test::read_text(dir / "zero.duet"));
  for (const char* trial : {"18_01.bvh", "23_14.bvh"}) {
    EXPECT_NE(warnings.find(std::string(trial) + ": frame 0 is an added rest pose"),
              std::string::npos)
        << warnings;
  }
  EXPECT_NE(warnings.find("--keep-rest-pose"), std::string::npos) << warnings;

  std::string output;
  EXPECT_EQ(train("both", "--drop-first 1 --keep-rest-pose", &output), 2) << output;
  EXPECT_NE(output.find("not both"), std::string::npos) << output;
  EXPECT_EQ(train("negative", "--drop-first -1", &output), 2) << output;
  EXPECT_NE(output.find("--drop-first must be ≥ 0"), std::string::npos) << output;
}

TEST(TrainHmmCli, BadInputFailsAndLeavesNoModel) {
  TempDir dir;
  test::write_text(dir / "bad.bvh", "HIERARCHY\nROOT\n");
  std::string output;
  const int status =
      run_command(quoted(duet_binary()) + " train hmm --input " + quoted(dir / "bad.bvh") +
                      " --states 3 --out " + quoted(dir / "m.duet"),
                  &output);
  EXPECT_NE(status, 0) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.duet"));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "bad.bvh") << "left behind: " << entry.path();
  }
}

TEST(TrainHmmCli, BadOptionsAreRefusedTogether) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  std::string output;
  const int status = run_command(
      quoted(duet_binary()) + " train hmm --input " + quoted(data_dir() / "cmu" / "18_01.bvh") +
          " --states 0 --fps -1 --out " + quoted(dir / "m.duet") + " 2>&1",
      &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_NE(output.find("--states"), std::string::npos) << output;
  EXPECT_NE(output.find("--fps"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.duet"));
}

// A flag value outside its set, or a missing option, is bad usage: exit 2, nothing written.
TEST(TrainHmmCli, FlagParsingErrorsExitTwoAndWriteNothing) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir dir;
  std::string output;
  const std::string input = quoted(data_dir() / "cmu" / "18_01.bvh");
  EXPECT_EQ(run_command(quoted(duet_binary()) + " train dual --pair " + input + " " + input +
                            " --turned-copies sideways --out " + quoted(dir / "d.duet") + " 2>&1",
                        &output),
            2)
      << output;
  EXPECT_NE(output.find("--turned-copies"), std::string::npos) << output;
  EXPECT_EQ(run_command(quoted(duet_binary()) + " train hmm --input " + input + " 2>&1", &output),
            2)
      << output;
  EXPECT_NE(output.find("is required"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "d.duet"));
  EXPECT_EQ(run_command(quoted(duet_binary()) + " --version > /dev/null", &output), 0);
}

}  // namespace
}  // namespace duet
