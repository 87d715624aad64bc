// `duet split`, `duet train combined` and `duet eval combined` run as a user would (thesis
// ch. 7) on the CMU handshake 18_01/19_01 (walk, shake hands; BVH T-pose dropped): the split
// points against a top-hat and peak search worked out here from the command's own curve, the
// plots and parts it writes, the combined model loading in `model show` and scoring in `score`,
// the evaluation's JSON (its summaries recomputed from its per-frame arrays), and bad
// parameters refused with a clear message, a non-zero exit and no output.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>

#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;
using test::data_dir;
using test::duet;
using test::duet_binary;
using test::quoted;
using test::run_command;
using test::run_json;
using test::run_text;
using test::TempDir;

std::string cmu(const std::string& trial) { return quoted(data_dir() / "cmu" / (trial + ".bvh")); }
const std::string kRead = " --unit cmu --drop-first 1";

bool is_png(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic + 1, 3) == "PNG" &&
         static_cast<unsigned char>(magic[0]) == 0x89;
}
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
Eigen::VectorXd to_vector(const nlohmann::json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    v(i) = j[static_cast<std::size_t>(i)].is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                    : j[static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

// One dual model for every test: training takes a fraction of a second but the files are shared.
class SegmentCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(data_dir() / "cmu/18_01.bvh")) return;
    dir_ = std::make_unique<TempDir>();
    nlohmann::json summary;
    ASSERT_EQ(run_json("train dual --pair " + cmu("18_01") + " " + cmu("19_01") + kRead +
                           " --states 8 --seed 1 --out " + quoted(dual()) + " --json",
                       summary),
              0);
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static fs::path dual() { return *dir_ / "dual.duet"; }
  std::string split_args() const {
    return "split --model " + quoted(dual()) + " --pair " + cmu("18_01") + " " + cmu("19_01") +
           kRead;
  }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> SegmentCli::dir_;

// The reference for the split points, from thesis §7.2 and morphology.hpp's conventions, written
// out naively: opening = max over the clipped windows containing t of the window minimum; the
// top-hat is f minus that; the default threshold is mean + 2 (population) sd of the top-hat;
// one split per maximal run above it, at its first maximum, frame 0 never a split.
Eigen::VectorXd reference_top_hat(const Eigen::VectorXd& f, int length) {
  const Eigen::Index n = f.size();
  const Eigen::Index a = (length - 1) / 2;
  Eigen::VectorXd eroded(n), opened(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    double m = std::numeric_limits<double>::infinity();
    for (Eigen::Index s = t - a; s <= t - a + length - 1; ++s) {
      if (s >= 0 && s < n) m = std::min(m, f(s));
    }
    eroded(t) = m;
  }
  for (Eigen::Index t = 0; t < n; ++t) {
    double m = -std::numeric_limits<double>::infinity();
    for (Eigen::Index s = t - (length - 1 - a); s <= t + a; ++s) {
      if (s >= 0 && s < n) m = std::max(m, eroded(s));
    }
    opened(t) = m;
  }
  return f - opened;
}

TEST_F(SegmentCli, SplitJsonMatchesAHandWrittenTopHatAndPeakSearch) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir out;
  nlohmann::json j;
  ASSERT_EQ(run_json(split_args() + " --element 9 --json --plot " + quoted(out / "plots") +
                         " --out-dir " + quoted(out / "parts"),
                     j),
            0);
  const long frames = j.at("frames").get<long>();
  // 303 captured frames at 120 fps resampled to the model's 30 fps.
  EXPECT_NEAR(static_cast<double>(frames), 303.0 / 4.0, 1.0);
  const Eigen::VectorXd difference = to_vector(j.at("curve").at("difference"));
  ASSERT_EQ(difference.size(), frames);
  const Eigen::VectorXd standard = to_vector(j.at("curve").at("standard"));
  const Eigen::VectorXd windowed = to_vector(j.at("curve").at("windowed"));
  EXPECT_LT((difference - (standard - windowed)).cwiseAbs().maxCoeff(), 1e-9);

  const Eigen::VectorXd top_hat = reference_top_hat(difference, 9);
  EXPECT_LT((top_hat - to_vector(j.at("curve").at("top_hat"))).cwiseAbs().maxCoeff(), 1e-9);
  const double mean = top_hat.mean();
  const double sd =
      std::sqrt((top_hat.array() - mean).square().sum() / static_cast<double>(top_hat.size()));
  const double threshold = mean + 2.0 * sd;
  EXPECT_NEAR(j.at("threshold").get<double>(), threshold, 1e-9);
  std::vector<long> expected;
  for (Eigen::Index t = 0; t < top_hat.size();) {
    if (!(top_hat(t) > threshold)) {
      ++t;
      continue;
    }
    Eigen::Index best = t;
    for (; t < top_hat.size() && top_hat(t) > threshold; ++t) {
      if (top_hat(t) > top_hat(best)) best = t;
    }
    if (best > 0) expected.push_back(static_cast<long>(best));
  }
  ASSERT_TRUE(j.at("splits").is_array());
  EXPECT_EQ(j.at("splits").get<std::vector<long>>(), expected);
  ASSERT_FALSE(expected.empty());

  // Parts: [0, s1), [s1, s2), …, [sk, frames), each written for A and B.
  const auto& parts = j.at("parts");
  ASSERT_EQ(parts.size(), expected.size() + 1);
  long begin = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const long end = k < expected.size() ? expected[k] : frames;
    EXPECT_EQ(parts[k].at("begin").get<long>(), begin);
    EXPECT_EQ(parts[k].at("end").get<long>(), end);
    const fs::path a_file = parts[k].at("a_file").get<std::string>();
    ASSERT_TRUE(fs::exists(a_file)) << a_file;
    nlohmann::json info;
    ASSERT_EQ(run_json("info " + quoted(a_file) + " --json", info), 0);
    EXPECT_EQ(info.at("frames").get<long>(), end - begin);
    EXPECT_TRUE(fs::exists(parts[k].at("b_file").get<std::string>()));
    begin = end;
  }
  EXPECT_TRUE(is_png(out / "plots" / "split_errors.png"));
  EXPECT_TRUE(is_png(out / "plots" / "split_tophat.png"));
}

TEST_F(SegmentCli, SplitBadParametersAreClearAndWriteNothing) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir out;
  const std::string outputs =
      " --plot " + quoted(out / "plots") + " --out-dir " + quoted(out / "parts");
  std::string text;
  // Element longer than the 76-frame curve: bad options.
  EXPECT_EQ(run_text(split_args() + " --element 500" + outputs, &text), 2) << text;
  EXPECT_TRUE(contains(text, "length 500 is longer than the curve")) << text;
  // A threshold no peak reaches: a computation that finds nothing.
  EXPECT_EQ(run_text(split_args() + " --threshold 1000000" + outputs, &text), 1) << text;
  EXPECT_TRUE(contains(text, "no peak of the top-hat")) << text;
  EXPECT_TRUE(contains(text, "threshold 1e+06")) << text;
  // Missing files name themselves.
  EXPECT_NE(run_text("split --model " + quoted(dual()) + " --pair " + quoted(out / "none.bvh") +
                         " " + cmu("19_01") + kRead + outputs,
                     &text),
            0);
  EXPECT_TRUE(contains(text, (out / "none.bvh").string() + ": no such file")) << text;
  EXPECT_NE(run_text("split --model " + quoted(out / "none.duet") + " --pair " + cmu("18_01") +
                         " " + cmu("19_01") + kRead + outputs,
                     &text),
            0);
  EXPECT_TRUE(contains(text, (out / "none.duet").string())) << text;
  // Every problem of the options at once.
  EXPECT_EQ(run_text(split_args() + " --element 0 --window 1" + outputs, &text), 2) << text;
  EXPECT_TRUE(contains(text, "--window must be ≥ 2")) << text;
  EXPECT_TRUE(contains(text, "element")) << text;
  EXPECT_TRUE(fs::is_empty(out.path())) << "a failed split left output behind";
}

std::string train_combined_args(const fs::path& model) {
  return "train combined --input " + cmu("18_01") + kRead + " --energy 0.97 --out " + quoted(model);
}

TEST_F(SegmentCli, TrainCombinedWithGivenSplitsLoadsInModelShowAndScores) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir out;
  nlohmann::json summary;
  ASSERT_EQ(run_json(train_combined_args(out / "c.duet") +
                         " --split 13,40 --states-per-part 3,4,4 --json",
                     summary),
            0);
  EXPECT_EQ(summary.at("states").get<long>(), 3 + 4 + 4);
  const auto& combined = summary.at("combined");
  EXPECT_EQ(combined.at("splits").get<std::vector<long>>(), (std::vector<long>{13, 40}));
  const auto& parts = combined.at("parts");
  ASSERT_EQ(parts.size(), 3u);
  const long frames = 76;  // 303 frames at 120 fps resampled to 30 (as `duet split` above)
  const std::vector<long> part_frames = {13, 40 - 13, frames - 40};
  const std::vector<long> first_states = {0, 3, 7};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(parts[k].at("frames").get<long>(), part_frames[k]);
    EXPECT_EQ(parts[k].at("first_state").get<long>(), first_states[k]);
  }

  nlohmann::json shown;
  ASSERT_EQ(run_json("model show " + quoted(out / "c.duet") + " --json", shown), 0);
  EXPECT_EQ(shown.at("kind").get<std::string>(), "hmm");
  EXPECT_EQ(shown.at("hmm").at("states").get<long>(), 11);
  EXPECT_EQ(shown.at("pose_frame").get<std::string>(), "body");
  // The transition matrix is row-stochastic after the joint re-estimation.
  const auto& transition = shown.at("hmm").at("transition");
  const auto& data = transition.is_object() ? transition.at("data") : transition;
  std::vector<double> a;
  for (const auto& x : data) {
    if (x.is_array()) {
      for (const auto& y : x) a.push_back(y.get<double>());
    } else {
      a.push_back(x.get<double>());
    }
  }
  ASSERT_EQ(a.size(), 121u);
  for (std::size_t i = 0; i < 11; ++i) {
    double row = 0.0;  // rows or columns: both layouts sum a row of A the same way transposed
    for (std::size_t c = 0; c < 11; ++c) row += a[i * 11 + c];
    double col = 0.0;
    for (std::size_t r = 0; r < 11; ++r) col += a[r * 11 + i];
    EXPECT_TRUE(std::abs(row - 1.0) < 1e-9 || std::abs(col - 1.0) < 1e-9) << i;
  }

  nlohmann::json scored;
  ASSERT_EQ(run_json("score --model " + quoted(out / "c.duet") + " --input " + cmu("18_01") +
                         kRead + " --json",
                     scored),
            0);
  const auto& input = scored.at("inputs").at(0);
  EXPECT_EQ(input.at("frames").get<long>(), frames);
  const double ll = input.at("log_likelihood").get<double>();
  EXPECT_TRUE(std::isfinite(ll));
  // The training data scores as the joint Baum–Welch's last log-likelihood said (its history
  // holds each iteration's value before that iteration's update: the last update is ≥ it).
  const auto history = combined.at("joint_log_likelihood").get<std::vector<double>>();
  ASSERT_FALSE(history.empty());
  EXPECT_GE(ll, history.back() - 1e-6 * std::abs(history.back()));
  const Eigen::VectorXd per_frame = to_vector(input.at("frame_log_likelihood"));
  EXPECT_NEAR(per_frame.sum(), ll, 1e-6 * std::abs(ll));
}

TEST_F(SegmentCli, TrainCombinedAutoSplitsWhereSplitDoesAndBicPicksTheSmallest) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir out;
  nlohmann::json split;
  ASSERT_EQ(run_json(split_args() + " --element 9 --json", split), 0);
  nlohmann::json summary;
  ASSERT_EQ(run_json(train_combined_args(out / "auto.duet") + " --split auto --model " +
                         quoted(dual()) + " --pair " + cmu("18_01") + " " + cmu("19_01") +
                         " --element 9 --bic --bic-min 2 --bic-max 4 --json",
                     summary),
            0);
  EXPECT_TRUE(summary.at("split").at("auto").get<bool>());
  // Same rate (30 fps) for the dual model and --fps: the splits are `duet split`'s.
  const auto splits = split.at("splits").get<std::vector<long>>();
  EXPECT_EQ(summary.at("combined").at("splits").get<std::vector<long>>(), splits);
  const auto& parts = summary.at("combined").at("parts");
  ASSERT_EQ(parts.size(), splits.size() + 1);
  long total = 0;
  for (const auto& part : parts) {
    // BIC: the chosen count is the candidate of smallest BIC (ties: fewer states).
    const auto& bic = part.at("bic");
    ASSERT_EQ(bic.size(), 3u);
    long best = -1;
    double best_value = std::numeric_limits<double>::infinity();
    for (const auto& candidate : bic) {
      if (candidate.at(1).get<double>() < best_value) {
        best_value = candidate.at(1).get<double>();
        best = candidate.at(0).get<long>();
      }
    }
    EXPECT_EQ(part.at("states").get<long>(), best);
    total += part.at("states").get<long>();
  }
  EXPECT_EQ(summary.at("states").get<long>(), total);
  nlohmann::json shown;
  ASSERT_EQ(run_json("model show " + quoted(out / "auto.duet") + " --json", shown), 0);
  EXPECT_EQ(shown.at("hmm").at("states").get<long>(), total);
}

TEST_F(SegmentCli, TrainCombinedBadListsAreListedTogetherAndWriteNothing) {
  DUET_REQUIRE_DATA("cmu/18_01.bvh");
  TempDir out;
  const fs::path model = out / "bad.duet";
  std::string text;
  EXPECT_EQ(run_text(train_combined_args(model) + " --split 13,x --states-per-part 3,,4", &text), 2)
      << text;
  EXPECT_TRUE(contains(text, "--split: 'x' (field 2 of '13,x') is not an integer")) << text;
  EXPECT_TRUE(contains(text, "--states-per-part: '' (field 2 of '3,,4') is not an integer"))
      << text;
  EXPECT_EQ(run_text(train_combined_args(model) + " --split 13 --states-per-part 3,0", &text), 2)
      << text;
  EXPECT_TRUE(contains(text, "--states-per-part: 0 (field 2 of '3,0') is less than 1")) << text;
  EXPECT_EQ(run_text(train_combined_args(model) + " --split 13, --states-per-part 3,3", &text), 2)
      << text;
  EXPECT_TRUE(contains(text, "field 2 of '13,'")) << text;
  EXPECT_EQ(run_text(train_combined_args(model) + " --split 13", &text), 2) << text;
  EXPECT_TRUE(contains(text, "give exactly one of --states-per-part")) << text;
  // A split past the end of the 76 frames.
  EXPECT_NE(run_text(train_combined_args(model) + " --split 500 --states-per-part 2,2", &text), 0);
  EXPECT_TRUE(contains(text, "500")) << text;
  // More parts than state counts.
  EXPECT_NE(run_text(train_combined_args(model) + " --split 13,40 --states-per-part 2,2", &text),
            0);
  EXPECT_TRUE(fs::is_empty(out.path())) << "a failed training left a model behind";
}

TEST_F(SegmentCli, EvalCombinedJsonHoldsBothModelsPerFrameAndItsSummariesAgree) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir out;
  nlohmann::json j;
  ASSERT_EQ(run_json("eval combined --train " + cmu("18_01") + " --test " + cmu("19_01") + kRead +
                         " --split 13,40 --states-per-part 3,4,4 --energy 0.97"
                         " --track-frames 4 --layers 2 --particles 16 --json --plot " +
                         quoted(out / "plots"),
                     j),
            0);
  EXPECT_EQ(j.at("states").get<long>(), 11);
  EXPECT_EQ(j.at("states_per_part").get<std::vector<long>>(), (std::vector<long>{3, 4, 4}));
  EXPECT_EQ(j.at("splits").get<std::vector<long>>(), (std::vector<long>{13, 40}));
  ASSERT_EQ(j.at("tests").size(), 1u);
  const auto& t = j.at("tests").at(0);
  EXPECT_EQ(t.at("frames").get<long>(), 76);
  const Eigen::VectorXd ll_n = to_vector(t.at("normal_frame_log_likelihood"));
  const Eigen::VectorXd ll_c = to_vector(t.at("combined_frame_log_likelihood"));
  ASSERT_EQ(ll_n.size(), 76);
  ASSERT_EQ(ll_c.size(), 76);
  EXPECT_NEAR(t.at("normal_mean_log_likelihood").get<double>(), ll_n.mean(),
              1e-9 * std::abs(ll_n.mean()));
  EXPECT_NEAR(t.at("combined_mean_log_likelihood").get<double>(), ll_c.mean(),
              1e-9 * std::abs(ll_c.mean()));
  const long ll_better = (ll_c.array() > ll_n.array()).count();
  EXPECT_EQ(t.at("frames_combined_better").get<long>(), ll_better);
  EXPECT_EQ(t.at("combined_better_in_all_frames").get<bool>(), ll_better == 76);

  const auto& tracking = t.at("tracking");
  const Eigen::VectorXd e_n = to_vector(tracking.at("normal_error_mm"));
  const Eigen::VectorXd e_c = to_vector(tracking.at("combined_error_mm"));
  ASSERT_EQ(e_n.size(), 4);
  ASSERT_EQ(e_c.size(), 4);
  // Errors of a tracked body in mm: positive and far below the size of the room.
  EXPECT_GT(e_n.minCoeff(), 0.0);
  EXPECT_LT(e_n.maxCoeff(), 5000.0);
  EXPECT_GT(e_c.minCoeff(), 0.0);
  EXPECT_LT(e_c.maxCoeff(), 5000.0);
  EXPECT_NEAR(tracking.at("normal_mean_error_mm").get<double>(), e_n.mean(), 1e-9);
  EXPECT_NEAR(tracking.at("combined_mean_error_mm").get<double>(), e_c.mean(), 1e-9);
  auto median4 = [](Eigen::VectorXd v) {
    std::sort(v.data(), v.data() + v.size());
    return (v(1) + v(2)) / 2.0;
  };
  EXPECT_NEAR(tracking.at("normal_median_error_mm").get<double>(), median4(e_n), 1e-9);
  EXPECT_NEAR(tracking.at("combined_median_error_mm").get<double>(), median4(e_c), 1e-9);
  const long better = (e_c.array() < e_n.array()).count();
  EXPECT_EQ(tracking.at("frames_combined_better").get<long>(), better);
  EXPECT_DOUBLE_EQ(tracking.at("fraction_combined_better").get<double>(), better / 4.0);
  EXPECT_EQ(tracking.at("combined_better_in_all_frames").get<bool>(), better == 4);
  // One held-out file: the overall summary is that file's.
  EXPECT_EQ(j.at("tracking").at("frames_combined_better").get<long>(), better);
  EXPECT_EQ(j.at("log_likelihood").at("frames_combined_better").get<long>(), ll_better);
  EXPECT_TRUE(is_png(out / "plots" / "combined_ll_1_19_01.png"));
  EXPECT_TRUE(is_png(out / "plots" / "combined_track_1_19_01.png"));
}

TEST_F(SegmentCli, EvalCombinedRefusesBadOptionsTogetherWithoutOutput) {
  DUET_REQUIRE_DATA("cmu/19_01.bvh");
  TempDir out;
  std::string text;
  EXPECT_EQ(run_text("eval combined --train " + cmu("18_01") + " --test " + cmu("19_01") + kRead +
                         " --split 13,y --states-per-part 3,4,4 --frame room --particles 1"
                         " --plot " +
                         quoted(out / "plots"),
                     &text),
            2)
      << text;
  EXPECT_TRUE(contains(text, "--split: 'y'")) << text;
  EXPECT_TRUE(contains(text, "tracking needs body-frame models")) << text;
  EXPECT_TRUE(contains(text, "--particles must be in 2..1000000, got 1")) << text;
  EXPECT_TRUE(fs::is_empty(out.path()));
}

}  // namespace
}  // namespace duet
