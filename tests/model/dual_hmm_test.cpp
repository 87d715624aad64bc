// DualHmm training recovers known per-state A and B poses from synthetic pairs; JSON round trip;
// mismatched pairs give clear errors.
#include "duet/model/dual_hmm.hpp"

#include <gtest/gtest.h>

#include <random>

#include "duet/io/error.hpp"

namespace duet {
namespace {

// Two states in runs of 50 frames. One point per person; B sits at z = 0 or 1000 by state and
// A at x = 0 or 500, each with N(0, 10²) noise per coordinate.
std::vector<TrainingPair> synthetic_pairs(std::vector<int>* truth) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z(0.0, 10.0);
  std::vector<TrainingPair> pairs(2);
  for (auto& pair : pairs) {
    pair.a.point_names = {"p"};
    pair.b.point_names = {"p"};
    pair.a.positions_mm.resize(200, 3);
    pair.b.positions_mm.resize(200, 3);
    for (int t = 0; t < 200; ++t) {
      const int s = (t / 50) % 2;
      truth->push_back(s);
      pair.a.positions_mm.row(t) << 500.0 * s + z(rng), z(rng), z(rng);
      pair.b.positions_mm.row(t) << z(rng), z(rng), 1000.0 * s + z(rng);
    }
  }
  return pairs;
}

// The thesis's training on the pairs as given (the turned copies have tests of their own).
DualHmmOptions small_options() {
  DualHmmOptions o;
  o.hmm.states = 2;
  o.eigenspace.dims = 3;
  o.turned_copies = TurnedCopies::None;
  return o;
}

TEST(DualHmm, RecoversPerStatePosesAndClusters) {
  std::vector<int> truth;
  const auto pairs = synthetic_pairs(&truth);
  const DualHmm model = DualHmm::train(pairs, small_options());
  const auto& p = model.parts();
  ASSERT_EQ(model.states(), 2);
  // Which learnt state is the B-at-1000 one.
  const Eigen::VectorXd top_b = p.eigenspace_b.reconstruct(p.emission_b.state(0).mean());
  const int high = top_b(2) > 500.0 ? 0 : 1;
  // Tolerance 5 mm: 200 frames of N(0, 10²) per state give a mean error of ~0.7 mm (σ/√200);
  // 5 mm also covers γ's soft weights at the few run boundaries.
  const Eigen::VectorXd a_high = p.eigenspace_a.reconstruct(p.emission_a.state(high).mean());
  const Eigen::VectorXd a_low = p.eigenspace_a.reconstruct(p.emission_a.state(1 - high).mean());
  EXPECT_NEAR(a_high(0), 500.0, 5.0);
  EXPECT_NEAR(a_low(0), 0.0, 5.0);
  const Eigen::VectorXd b_low = p.eigenspace_b.reconstruct(p.emission_b.state(1 - high).mean());
  EXPECT_NEAR(b_low(2), 0.0, 5.0);
  // Clusters: blobs 1000 mm apart with σ = 10 mm are separated exactly.
  for (int i = 0; i < 2; ++i)
    for (Eigen::Index f : p.clusters[static_cast<std::size_t>(i)])
      EXPECT_EQ(truth[static_cast<std::size_t>(f)] == 1, i == high) << "frame " << f;
  EXPECT_EQ(p.clusters[0].size() + p.clusters[1].size(), 400u);
  EXPECT_EQ(p.next_frame(199), 199);  // end of the first recording
  EXPECT_EQ(p.next_frame(200), 201);
  // B's mean pose: half the frames at z = 1000.
  EXPECT_NEAR(p.mean_b_pose(2), 500.0, 5.0);
}

TEST(DualHmm, JsonRoundTripIsExact) {
  std::vector<int> truth;
  const DualHmm model = DualHmm::train(synthetic_pairs(&truth), small_options());
  const DualHmm back = DualHmm::from_json(model.to_json());
  EXPECT_EQ(back.to_json().dump(), model.to_json().dump());
  nlohmann::json broken = model.to_json();
  broken.erase("clusters");
  EXPECT_THROW(DualHmm::from_json(broken, "m.duet"), ParseError);
}

// A file written before A's full frames were stored loads, with them rebuilt from the reduced
// frames (the synthetic pairs have one point and the model keeps all 3 dimensions, so the
// rebuild must equal the A frames training stored); a file whose A frames have the wrong size is a
// clear ParseError.
TEST(DualHmm, FilesWithoutOrWithBrokenAFramesAreHandled) {
  std::vector<int> truth;
  const DualHmm model = DualHmm::train(synthetic_pairs(&truth), small_options());
  nlohmann::json old = model.to_json();
  old.erase("a_frames");
  const DualHmm back = DualHmm::from_json(old, "old.duet");
  const Eigen::MatrixXd rebuilt =
      model.parts().eigenspace_a.reconstruct_frames(model.parts().a_reduced);
  EXPECT_TRUE(back.parts().a_frames.isApprox(rebuilt, 1e-12));
  nlohmann::json broken = model.to_json();
  broken["a_frames"]["rows"] = broken["a_frames"]["rows"].get<int>() - 1;
  auto& data = broken["a_frames"]["data"];
  for (int c = 0; c < broken["a_frames"]["cols"].get<int>(); ++c) data.erase(data.size() - 1);
  try {
    DualHmm::from_json(broken, "m.duet");
    ADD_FAILURE() << "a short a_frames was accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("full A frames"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("m.duet"), std::string::npos) << e.what();
  }
}

TEST(DualHmm, MismatchedPairsGiveClearErrors) {
  std::vector<int> truth;
  auto pairs = synthetic_pairs(&truth);
  pairs[1].b.positions_mm.conservativeResize(150, 3);
  try {
    DualHmm::train(pairs, small_options());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("training pair 2: A has 200 frames, B 150"),
              std::string::npos);
  }
  pairs = synthetic_pairs(&truth);
  pairs[0].b.point_names = {"p", "q"};
  pairs[0].b.positions_mm = Eigen::MatrixXd::Zero(200, 6);
  pairs[1].b = pairs[0].b;
  EXPECT_THROW(DualHmm::train(pairs, small_options()), InvalidArgument);  // pooled needs same P
  EXPECT_THROW(DualHmm::train({}, small_options()), InvalidArgument);
}

// A facing B across the room: A's two points at x = −500 (and z = 100 in front of it), B's at
// x = +500, y as given. The midpoint of their mean ground positions is (x, z) = (0, 50).
TrainingPair facing_pair(double a_x, double b_x, Eigen::Index frames = 20) {
  TrainingPair pair;
  pair.a.point_names = pair.b.point_names = {"p", "q"};
  pair.a.positions_mm.resize(frames, 6);
  pair.b.positions_mm.resize(frames, 6);
  for (Eigen::Index t = 0; t < frames; ++t) {
    const double y = 1000.0 + static_cast<double>(t);
    pair.a.positions_mm.row(t) << a_x, y, 0.0, a_x, y + 300.0, 100.0;
    pair.b.positions_mm.row(t) << b_x, y, 0.0, b_x, y + 300.0, 100.0;
  }
  return pair;
}

TEST(TurnedCopies, TurnAboutTheVerticalThroughThePairsMidpoint) {
  const TrainingPair pair = facing_pair(-500.0, 500.0);
  const TrainingPair copy = turned_copy(pair);
  // (x, z) → (2·0 − x, 2·50 − z), heights kept: A's first point (−500, y, 0) → (500, y, 100),
  // its second (−500, y + 300, 100) → (500, y + 300, 0); B the other way.
  for (Eigen::Index t = 0; t < 20; ++t) {
    const double y = 1000.0 + static_cast<double>(t);
    Eigen::VectorXd a(6), b(6);
    a << 500.0, y, 100.0, 500.0, y + 300.0, 0.0;
    b << -500.0, y, 100.0, -500.0, y + 300.0, 0.0;
    EXPECT_TRUE(copy.a.positions_mm.row(t).transpose().isApprox(a, 1e-12)) << t;
    EXPECT_TRUE(copy.b.positions_mm.row(t).transpose().isApprox(b, 1e-12)) << t;
  }
  EXPECT_EQ(copy.a.point_names, pair.a.point_names);
}

TEST(TurnedCopies, MissingAddsOnlyTheLayoutsNoPairTakes) {
  // Both pairs stand the same way round: each one's turned copy is a layout nobody took.
  const std::vector<TrainingPair> same = {facing_pair(-500.0, 500.0), facing_pair(-450.0, 520.0)};
  EXPECT_EQ(with_turned_copies(same, TurnedCopies::Missing).size(), 4u);
  EXPECT_EQ(with_turned_copies(same, TurnedCopies::None).size(), 2u);
  // One pair each way round: the layouts are covered (A within half the A–B distance).
  const std::vector<TrainingPair> both = {facing_pair(-500.0, 500.0), facing_pair(480.0, -510.0)};
  EXPECT_EQ(with_turned_copies(both, TurnedCopies::Missing).size(), 2u);
  const auto all = with_turned_copies(both, TurnedCopies::All);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_TRUE(all[0].a.positions_mm.isApprox(both[0].a.positions_mm));  // the pairs come first
  EXPECT_TRUE(all[2].a.positions_mm.isApprox(turned_copy(both[0]).a.positions_mm));
  EXPECT_EQ(parse_turned_copies(to_string(TurnedCopies::Missing)), TurnedCopies::Missing);
  EXPECT_THROW(parse_turned_copies("some"), InvalidArgument);
}

TEST(TurnedCopies, TrainingKeepsTheRecordedFramesApartAndTheBaselinesOnThem) {
  std::vector<int> truth;
  const auto pairs = synthetic_pairs(&truth);
  DualHmmOptions with = small_options();
  with.turned_copies = TurnedCopies::All;
  DualHmmReport report;
  const DualHmm model = DualHmm::train(pairs, with, &report);
  const DualHmm plain = DualHmm::train(pairs, small_options());
  const auto& p = model.parts();
  EXPECT_EQ(report.turned_copies, 2);
  EXPECT_EQ(p.recorded_frames, 400);
  ASSERT_EQ(p.b_frames.rows(), 800);
  EXPECT_TRUE(p.b_frames.topRows(400).isApprox(plain.parts().b_frames));
  EXPECT_TRUE(p.b_frames.bottomRows(200).isApprox(turned_copy(pairs[1]).b.positions_mm));
  // B's mean pose is the recorded frames' (the copies would move it to the midpoint).
  EXPECT_TRUE(p.mean_b_pose.isApprox(plain.parts().mean_b_pose, 1e-12));
  EXPECT_EQ(p.next_frame(599), 599);  // the first copy is a recording of its own
  // λ, the eigenspaces and the clusters are the recorded pairs' alone.
  EXPECT_EQ(p.transition, plain.parts().transition);
  EXPECT_EQ(p.emission_a.to_json(), plain.parts().emission_a.to_json());
  EXPECT_EQ(p.emission_b.to_json(), plain.parts().emission_b.to_json());
  EXPECT_EQ(p.clusters, plain.parts().clusters);
  // The file keeps the count, and a file without copies has no key (it stays as it was).
  const DualHmm back = DualHmm::from_json(model.to_json());
  EXPECT_EQ(back.parts().recorded_frames, 400);
  EXPECT_FALSE(plain.to_json().contains("recorded_frames"));
  EXPECT_EQ(DualHmm::from_json(plain.to_json()).parts().recorded_frames, 400);
  nlohmann::json broken = model.to_json();
  broken["recorded_frames"] = 801;
  EXPECT_THROW(DualHmm::from_json(broken, "m.duet"), ParseError);
}

// The HMM's, the eigenspace's and the body frame's problems in one list, under "dual HMM".
TEST(DualHmm, OptionsListEveryProblem) {
  EXPECT_TRUE(DualHmmOptions{}.problems().empty());
  DualHmmOptions options;
  options.hmm.baum_welch.max_iterations = -1;
  options.eigenspace.dims = 0;
  options.body_frame.heading_frames = 0;
  const std::vector<std::string> p = options.problems();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], "max_iterations must be ≥ 0, got -1");
  EXPECT_EQ(p[1], "dims must be at least 1, got 0");
  EXPECT_EQ(p[2], "body frame heading_frames must be ≥ 1, got 0");
  try {
    DualHmm::train({}, options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "dual HMM: " + p[0] + "; " + p[1] + "; " + p[2]);
  }
}

}  // namespace
}  // namespace duet
