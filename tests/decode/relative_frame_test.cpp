// The relative frame of the response (beyond the thesis; docs/model.md §Dual HMM), end to end: a
// pair where B's pose is a fixed rigid function of A's pose in A's body frame, while the pair
// wanders and turns about the room. Trained in the relative frame, the generated B for a new
// trajectory (other place, other headings, the same gestures) must reproduce the true B almost
// exactly; the room frame cannot, which the test also checks so that it could fail.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "duet/decode/evaluation.hpp"
#include "duet/decode/response.hpp"
#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A's body-frame pose (facing +Z, root at the origin) for gesture g: hhi points torso,
// shoulder_3 (left, +X), shoulder_4, hand_7, hand_8; the hands take one of three places.
Eigen::Matrix<double, 5, 3> a_body_pose(int g) {
  Eigen::Matrix<double, 5, 3> pose;
  pose << 0, 1200, 0,  // torso
      200, 1400, 0,    // shoulder_3 (left)
      -200, 1400, 0,   // shoulder_4 (right)
      0, 0, 0, 0, 0, 0;
  const double hand_l[3][3] = {{300, 900, 100}, {300, 1500, 400}, {250, 1900, 100}};
  const double hand_r[3][3] = {{-300, 900, 100}, {-250, 1200, 500}, {-300, 1000, 300}};
  pose.row(3) << hand_l[g][0], hand_l[g][1], hand_l[g][2];
  pose.row(4) << hand_r[g][0], hand_r[g][1], hand_r[g][2];
  return pose;
}

Eigen::Matrix3d about_y(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// B's points in A's body frame: the gesture after `g` (B answers), turned to face A (π about Y)
// and standing 1000 mm in front of A and 150 mm to its left.
Eigen::Matrix<double, 5, 3> b_body_pose(int g) {
  const Eigen::Matrix<double, 5, 3> own = a_body_pose((g + 1) % 3);
  const Eigen::Matrix3d r = about_y(kPi);
  Eigen::Matrix<double, 5, 3> out;
  for (int q = 0; q < 5; ++q)
    out.row(q) = (r * own.row(q).transpose() + Eigen::Vector3d(150, 0, 1000)).transpose();
  return out;
}

// A pair: gestures in runs of 20 frames; A's root walks from `start` and A's heading turns by
// `turn_per_frame` (radians) — body frame → room is a rotation by the heading about Y, then the
// root's ground position. Small per-frame noise (σ = 1 mm) keeps covariances full rank.
TrainingPair make_pair(const Eigen::Vector3d& start, double heading0, double turn_per_frame,
                       int frames, int gesture_offset, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  TrainingPair pair;
  pair.a.point_names = {"torso", "shoulder_3", "shoulder_4", "hand_7", "hand_8"};
  pair.b.point_names = pair.a.point_names;
  pair.a.fps = pair.b.fps = 30.0;
  pair.a.positions_mm.resize(frames, 15);
  pair.b.positions_mm.resize(frames, 15);
  for (int t = 0; t < frames; ++t) {
    const int g = (t / 20 + gesture_offset) % 3;
    const Eigen::Matrix3d r = about_y(heading0 + turn_per_frame * t);
    const Eigen::Vector3d root = start + Eigen::Vector3d(3.0 * t, 0.0, -2.0 * t);
    const auto a = a_body_pose(g);
    const auto b = b_body_pose(g);
    for (int q = 0; q < 5; ++q) {
      const Eigen::Vector3d jitter(noise(rng), noise(rng), noise(rng));
      pair.a.positions_mm.row(t).segment<3>(3 * q) =
          (r * a.row(q).transpose() + root + jitter).transpose();
      pair.b.positions_mm.row(t).segment<3>(3 * q) = (r * b.row(q).transpose() + root).transpose();
    }
  }
  return pair;
}

DualHmmOptions options_for(CoordinateFrame frame) {
  DualHmmOptions o;
  o.hmm.states = 3;
  o.eigenspace.dims = 6;
  o.frame = frame;
  return o;
}

double mean_error(const DualHmm& model, const TrainingPair& test, const ResponseOptions& options) {
  const ResponseResult r = respond(model, test.a, options);
  return per_frame_error_mm(r.b.positions_mm, test.b.positions_mm).mean();
}

class RelativeFrame : public ::testing::TestWithParam<DecoderKind> {};

TEST_P(RelativeFrame, ReproducesARigidlyAttachedPartner) {
  // Training: two recordings in different places, turning slowly in opposite senses.
  const std::vector<TrainingPair> train = {make_pair({0, 0, 0}, 0.3, 0.01, 120, 0, 1),
                                           make_pair({2000, 0, -1500}, 2.0, -0.015, 120, 1, 2)};
  // Test: elsewhere, facing elsewhere, turning faster, gestures in another order of start.
  const TrainingPair test = make_pair({-3000, 0, 2500}, -1.2, 0.02, 100, 2, 3);
  ResponseOptions options = thesis_response_options();
  options.decoder.kind = GetParam();
  options.decoder.window_start = WindowStart::ModelPrior;
  options.reconstruct_reduced = false;  // the stored training frame: no PCA loss
  options.smoothing.weights = {1.0};    // the true B jumps between gestures: keep them sharp
  const DualHmm relative = DualHmm::train(train, options_for(CoordinateFrame::Body));
  const double relative_error = mean_error(relative, test, options);
  // Every training B frame equals the true B of its gesture exactly in A's body frame; the body
  // frame is computed from A's jittered shoulders (σ = 1 mm over 400 mm ⇒ heading error
  // ~0.005 rad ⇒ ~6 mm at 1.2 m) and root (1 mm), so the error is a few mm. 15 mm bounds it; a
  // wrong transform (or inverse) would leave hundreds of mm (B stands 1 m away).
  RecordProperty("relative_error_mm", std::to_string(relative_error));
  EXPECT_LT(relative_error, 15.0);
  // The nearest-neighbour baseline, which shares the frame mapping, is as exact.
  const double nn_error =
      per_frame_error_mm(nearest_neighbour_baseline(relative, test.a).positions_mm,
                         test.b.positions_mm)
          .mean();
  EXPECT_LT(nn_error, 15.0);
  // In the room frame the test trajectory is far from every training place (≥ 3 m), so B's
  // error is large: the relative frame is what made the answer exact.
  const DualHmm room = DualHmm::train(train, options_for(CoordinateFrame::Room));
  const double room_error = mean_error(room, test, options);
  RecordProperty("room_error_mm", std::to_string(room_error));
  EXPECT_GT(room_error, 500.0);
}

// Inner cross-validation must find the relative frame here without seeing a test pair: each
// training recording is in another place, so leaving one out is the same situation as a new
// place, where the room frame fails by metres (above). Scores do not depend on the threads.
TEST(InnerCrossValidation, ChoosesTheRelativeFrameForARigidlyAttachedPartner) {
  std::vector<NamedPair> train = {{"a", make_pair({0, 0, 0}, 0.3, 0.01, 100, 0, 1)},
                                  {"b", make_pair({2000, 0, -1500}, 2.0, -0.015, 100, 1, 2)},
                                  {"c", make_pair({-3000, 0, 2500}, -1.2, 0.02, 100, 2, 3)}};
  const std::vector<int> groups = {0, 1, 2};
  ResponseOptions response = thesis_response_options();
  response.decoder.window_start = WindowStart::ModelPrior;
  response.smoothing.weights = {1.0};
  std::vector<ResponseCandidate> candidates = {
      {"room", options_for(CoordinateFrame::Room), response},
      {"relative", options_for(CoordinateFrame::Body), response}};
  const CandidateSelection one = select_by_inner_cross_validation(train, groups, candidates, 2, 1);
  EXPECT_EQ(one.chosen, 1u);
  ASSERT_EQ(one.scores.size(), 2u);
  EXPECT_EQ(one.scores[1].name, "relative");
  EXPECT_LT(one.scores[1].inner_error_mm, 30.0);
  EXPECT_GT(one.scores[0].inner_error_mm, 500.0);
  const CandidateSelection two = select_by_inner_cross_validation(train, groups, candidates, 2, 2);
  EXPECT_EQ(two.chosen, one.chosen);
  for (std::size_t c = 0; c < candidates.size(); ++c)
    EXPECT_EQ(two.scores[c].inner_error_mm, one.scores[c].inner_error_mm);
  // Listed the other way round, the choice follows the candidate, not the position.
  std::swap(candidates[0], candidates[1]);
  EXPECT_EQ(select_by_inner_cross_validation(train, groups, candidates, 2, 1).chosen, 0u);
}

TEST(InnerCrossValidation, RejectsOneGroupAndMismatchedSizes) {
  const std::vector<NamedPair> train = {{"a", make_pair({0, 0, 0}, 0.3, 0.01, 60, 0, 1)},
                                        {"b", make_pair({900, 0, 0}, 0.1, 0.01, 60, 1, 2)}};
  const std::vector<ResponseCandidate> candidates = {
      {"room", options_for(CoordinateFrame::Room), thesis_response_options()}};
  EXPECT_THROW(select_by_inner_cross_validation(train, {4, 4}, candidates), InvalidArgument);
  EXPECT_THROW(select_by_inner_cross_validation(train, {0}, candidates), InvalidArgument);
  EXPECT_THROW(select_by_inner_cross_validation(train, {0, 1}, {}), InvalidArgument);
}

// body_from_room by hand: A's root at (1000, 900, 2000); frame 0 faces +X (left shoulder towards
// −Z), frame 1 faces +Z (left towards +X). Per frame (heading_frames 1), frame 1's transform is
// the identity turn; averaged over both (unit facings summed: (1, 0, 1)), the heading is 45°, so
// the transform turns by −45° about Y and brings the root onto the vertical axis.
TEST(BodyFrame, AveragesTheHeadingOverEarlierFrames) {
  MotionClip a;
  a.point_names = {"torso", "shoulder_3", "shoulder_4"};
  a.positions_mm.resize(2, 9);
  a.positions_mm.row(0) << 1000, 900, 2000, 1000, 1100, 1800, 1000, 1100, 2200;
  a.positions_mm.row(1) << 1000, 900, 2000, 1200, 1100, 2000, 800, 1100, 2000;
  BodyFrameSpec spec;
  const SceneTransform one = body_from_room(a, 1, spec);
  // 1e-12: a handful of roundings on millimetre-sized values.
  EXPECT_TRUE(one.rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_TRUE(one.translation_mm.isApprox(Eigen::Vector3d(-1000, 0, -2000), 1e-12));
  spec.heading_frames = 2;
  const SceneTransform two = body_from_room(a, 1, spec);
  EXPECT_TRUE(two.rotation.isApprox(about_y(-kPi / 4), 1e-12));
  // The root goes to (0, 900, 0): height kept, ground position removed.
  const Eigen::Vector3d root = two.rotation * Eigen::Vector3d(1000, 900, 2000) + two.translation_mm;
  EXPECT_NEAR(root.x(), 0.0, 1e-9);
  EXPECT_NEAR(root.y(), 900.0, 1e-9);
  EXPECT_NEAR(root.z(), 0.0, 1e-9);
  // Frame 0 has no frame before it: the average is frame 0's own heading (+X, i.e. 90°).
  EXPECT_TRUE(body_from_room(a, 0, spec).rotation.isApprox(about_y(-kPi / 2), 1e-12));
  spec.heading_frames = 0;
  EXPECT_THROW(body_from_room(a, 1, spec), InvalidArgument);
}

// The stream keeps the last heading_frames A frames itself: streaming (one frame at a time)
// equals the batch baselines, which see the whole clip, and differs from the per-frame heading.
TEST(RelativeFrame, AveragedHeadingStreamsLikeBatch) {
  const std::vector<TrainingPair> train = {make_pair({0, 0, 0}, 0.3, 0.01, 120, 0, 1)};
  const TrainingPair test = make_pair({-3000, 0, 2500}, -1.2, 0.05, 60, 2, 3);
  DualHmmOptions o = options_for(CoordinateFrame::Body);
  o.body_frame.heading_frames = 5;
  const DualHmm model = DualHmm::train(train, o);
  EXPECT_EQ(DualHmm::from_json(model.to_json()).parts().body_frame.heading_frames, 5);
  ResponseOptions options = thesis_response_options();
  options.decoder.kind = DecoderKind::Online;
  options.smoothing.weights = {1.0};
  options.reconstruct_reduced = false;
  const ResponseResult r = respond(model, test.a, options);
  // With one tap and exact training frames, each output is training frame j's B mapped back by
  // the input frame's transform: recompute it from the batch transform.
  for (Eigen::Index t = 0; t < test.a.frames(); ++t) {
    SceneTransform tr;
    model.a_in_model_frame(test.a, t, &tr);
    const Eigen::VectorXd expected = transformed_pose(
        model.parts().b_frames.row(r.training_frames[static_cast<std::size_t>(t)]).transpose(),
        tr.inverse());
    // Relative 1e-12: the same arithmetic on the same numbers, up to a few roundings.
    EXPECT_TRUE(r.b.positions_mm.row(t).transpose().isApprox(expected, 1e-12)) << "frame " << t;
  }
  // Turning 0.05 rad a frame, a 5-frame mean heading lags by 0.1 rad: B (1 m away) moves ~100 mm.
  SceneTransform per_frame, averaged;
  model.a_in_model_frame(test.a, 30, &averaged);
  per_frame = body_from_room(test.a, 30, BodyFrameSpec{});
  EXPECT_GT((averaged.rotation - per_frame.rotation).norm(), 0.09);
}

INSTANTIATE_TEST_SUITE_P(Decoders, RelativeFrame,
                         ::testing::Values(DecoderKind::Standard, DecoderKind::Windowed,
                                           DecoderKind::Online));

}  // namespace
}  // namespace duet
