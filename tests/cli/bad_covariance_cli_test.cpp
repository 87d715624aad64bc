// A model file whose Gaussian state has a covariance that is not positive definite is unreadable
// input to every command that loads it: `duet respond --model` (a dual model) and `duet score
// --model` (an hmm model) both exit 3 with one line naming the file and the key, and write
// nothing. The same files unbroken are answered (exit 0), so the 3 is the covariance's doing.

#include <gtest/gtest.h>

#include <random>

#include "duet/io/pose_csv.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using test::quoted;
using test::run_text;
using test::TempDir;

// Two one-point people in runs of 50 frames: A at x = 0 or 500 mm, B at z = 0 or 1000 mm by
// state, N(0, 10²) noise per coordinate.
TrainingPair synthetic_pair() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 10.0);
  TrainingPair pair;
  pair.a.point_names = pair.b.point_names = {"p"};
  pair.a.fps = pair.b.fps = 30.0;
  pair.a.positions_mm.resize(200, 3);
  pair.b.positions_mm.resize(200, 3);
  for (int t = 0; t < 200; ++t) {
    const int s = (t / 50) % 2;
    pair.a.positions_mm.row(t) << 500.0 * s + noise(rng), noise(rng), noise(rng);
    pair.b.positions_mm.row(t) << noise(rng), noise(rng), 1000.0 * s + noise(rng);
  }
  return pair;
}

// Symmetric with eigenvalues 1, −1, 1.
nlohmann::json indefinite_3x3() {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(3, 3);
  m(1, 1) = -1.0;
  return matrix_to_json(m);
}

void expect_refused(int status, const std::string& output, const std::filesystem::path& model,
                    const std::string& key, const std::filesystem::path& out) {
  EXPECT_EQ(status, 3) << output;
  EXPECT_NE(output.find(model.string()), std::string::npos) << output;
  EXPECT_NE(output.find(key), std::string::npos) << output;
  EXPECT_NE(output.find("positive definite"), std::string::npos) << output;
  if (!out.empty()) {
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST(BadCovarianceCli, RespondRefusesADualModelWithAnIndefiniteCovariance) {
  TempDir dir;
  const TrainingPair pair = synthetic_pair();
  DualHmmOptions options;
  options.hmm.states = 2;
  options.eigenspace.dims = 3;
  const DualHmm model = DualHmm::train({pair}, options);
  write_pose_csv(dir / "a.csv", pair.a);
  std::string output;
  model.save((dir / "good.duet").string());
  ASSERT_EQ(run_text("respond --model " + quoted(dir / "good.duet") + " --input " +
                         quoted(dir / "a.csv") + " --out " + quoted(dir / "good.csv"),
                     &output),
            0)
      << output;
  EXPECT_TRUE(std::filesystem::exists(dir / "good.csv"));

  nlohmann::json body = model.to_json();
  body["emission_a"]["covariances"][1] = indefinite_3x3();
  write_model_file(dir / "bad.duet", "dual", body);
  const int status = run_text("respond --model " + quoted(dir / "bad.duet") + " --input " +
                                  quoted(dir / "a.csv") + " --out " + quoted(dir / "bad.csv"),
                              &output);
  expect_refused(status, output, dir / "bad.duet", "dual.emission_a.covariances[1]",
                 dir / "bad.csv");
}

TEST(BadCovarianceCli, ScoreRefusesAnHmmModelWithAnIndefiniteCovariance) {
  TempDir dir;
  const TrainingPair pair = synthetic_pair();
  MotionModelOptions options;
  options.frame = CoordinateFrame::Room;  // one point has no heading
  options.eigenspace.dims = 3;
  options.hmm.states = 2;
  const MotionModel model = train_motion_model({pair.a}, options);
  write_pose_csv(dir / "a.csv", pair.a);
  std::string output;
  save_motion_model(dir / "good.duet", model);
  ASSERT_EQ(
      run_text("score --model " + quoted(dir / "good.duet") + " --input " + quoted(dir / "a.csv"),
               &output),
      0)
      << output;

  nlohmann::json body = model.to_json();
  body["hmm"]["covariances"][0] = indefinite_3x3();
  write_model_file(dir / "bad.duet", "hmm", body);
  const int status = run_text(
      "score --model " + quoted(dir / "bad.duet") + " --input " + quoted(dir / "a.csv"), &output);
  expect_refused(status, output, dir / "bad.duet", "hmm.covariances[0]", {});
}

}  // namespace
}  // namespace duet
