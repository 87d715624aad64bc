// The response by neighbour means, the error split, and the automatic choice of a response
// model from its training pairs (choose_response_model): hand-computed cases and synthetic
// partners whose right answer is known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "duet/decode/evaluation.hpp"
#include "duet/decode/response.hpp"
#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

TEST(NearestRows, OrdersByDistanceAndBreaksTiesByRow) {
  Eigen::MatrixXd m(5, 2);
  m << 0, 0,  //
      3, 4,   // 5 from the origin
      1, 0,   // 1
      0, 1,   // 1 (tie with row 2)
      10, 0;
  const Eigen::Vector2d origin(0, 0);
  EXPECT_EQ(nearest_rows(m, origin, 3), (std::vector<Eigen::Index>{0, 2, 3}));
  EXPECT_EQ(nearest_rows(m, origin, 99), (std::vector<Eigen::Index>{0, 2, 3, 1, 4}));
  // Among a subset only.
  EXPECT_EQ(nearest_rows(m, origin, 2, {4, 1, 3}), (std::vector<Eigen::Index>{3, 1}));
  EXPECT_THROW(nearest_rows(m, origin, 0), InvalidArgument);
  EXPECT_THROW(nearest_rows(m, Eigen::Vector3d(0, 0, 0), 1), DimensionError);
}

MotionClip two_points(const Eigen::MatrixXd& positions) {
  MotionClip clip;
  clip.point_names = {"torso", "hand"};
  clip.fps = 30.0;
  clip.positions_mm = positions;
  return clip;
}

TEST(ErrorSplit, SeparatesPlacementPoseLagAndJumps) {
  // Truth: the torso still at the origin, the hand swinging along x as 100 sin(t / 5).
  const int frames = 120;
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(frames, 6);
  for (int t = 0; t < frames; ++t) truth(t, 3) = 100.0 * std::sin(t / 5.0);
  // Generated: the same motion 4 frames late, and the whole body 30 mm off along z.
  Eigen::MatrixXd generated = Eigen::MatrixXd::Zero(frames, 6);
  for (int t = 0; t < frames; ++t) {
    generated(t, 3) = 100.0 * std::sin(std::max(0, t - 4) / 5.0);
    generated(t, 2) = 30.0;
    generated(t, 5) = 30.0;
  }
  const ErrorSplit s = split_error(two_points(generated), two_points(truth));
  EXPECT_NEAR(s.placement_mm, 30.0, 1e-9);
  // Aligned on the torso the lateness is all that is left, so pose > 0 but lag = 4 explains it.
  EXPECT_GT(s.pose_mm, 10.0);
  EXPECT_EQ(s.lag_frames, 4);
  // At lag 4 only the 30 mm offset remains (every point 30 mm off, frames 4… exactly).
  EXPECT_NEAR(s.lagged_error_mm, 30.0, 1e-9);
  // Jumps: the hand's moves (the torso's are 0) over the 119 steps, halved over the 2 points;
  // the generated B holds still for its first 4 steps, then repeats the truth's steps 1…115.
  double truth_jump = 0.0, generated_jump = 0.0;
  for (int t = 1; t < frames; ++t) {
    const double step = 100.0 * std::abs(std::sin(t / 5.0) - std::sin((t - 1) / 5.0));
    truth_jump += step;
    if (t <= frames - 1 - 4) generated_jump += step;
  }
  EXPECT_NEAR(s.truth_jump_mm, truth_jump / (frames - 1) / 2.0, 1e-9);
  EXPECT_NEAR(s.jump_mm, generated_jump / (frames - 1) / 2.0, 1e-9);
  EXPECT_THROW(split_error(two_points(generated.topRows(10)), two_points(truth)), DimensionError);
}

// A walks around the room along a circle; B stands 800 mm in front of A, facing A, and raises
// its hand as A raises its own (a rigid partner in A's body frame), or B stays at a fixed spot
// of the room and raises its hand `lag` frames after A (a room-anchored, late partner).
struct Synthetic {
  bool rigid = true;
  int lag = 0;
  double walk_radius_mm = 1500.0;
};

std::pair<MotionClip, MotionClip> synthetic_pair(const Synthetic& s, int frames, double phase,
                                                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 5.0);
  MotionClip a, b;
  a.point_names = b.point_names = {"torso", "shoulder_3", "shoulder_4", "hand_7"};
  a.fps = b.fps = 30.0;
  a.positions_mm.resize(frames, 12);
  b.positions_mm.resize(frames, 12);
  auto raise = [phase](int t) { return 400.0 * (0.5 + 0.5 * std::sin(0.11 * t + phase)); };
  for (int t = 0; t < frames; ++t) {
    const double angle = s.rigid ? 0.01 * t + phase : 0.3 * std::sin(0.05 * t + phase);
    const double radius = s.rigid ? s.walk_radius_mm : 100.0;
    const Eigen::Vector3d root(radius * std::cos(angle), 1000.0, radius * std::sin(angle));
    // A faces along the circle's tangent (rigid) or along +x (anchored).
    const double heading = s.rigid ? angle + std::numbers::pi / 2 : 0.0;
    const Eigen::Vector3d forward(std::sin(heading), 0.0, std::cos(heading));
    const Eigen::Vector3d left(std::cos(heading), 0.0, -std::sin(heading));
    auto put = [&](MotionClip& c, int p, const Eigen::Vector3d& x) {
      for (int k = 0; k < 3; ++k) c.positions_mm(t, 3 * p + k) = x(k) + noise(rng);
    };
    put(a, 0, root);
    put(a, 1, root + 200.0 * left + Eigen::Vector3d(0, 400, 0));
    put(a, 2, root - 200.0 * left + Eigen::Vector3d(0, 400, 0));
    put(a, 3, root + 250.0 * left + 300.0 * forward + Eigen::Vector3d(0, raise(t), 0));
    const Eigen::Vector3d b_root =
        s.rigid ? Eigen::Vector3d(root + 800.0 * forward) : Eigen::Vector3d(2000.0, 1000.0, 0.0);
    const Eigen::Vector3d b_left = s.rigid ? Eigen::Vector3d(-left) : Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d b_forward =
        s.rigid ? Eigen::Vector3d(-forward) : Eigen::Vector3d(-1, 0, 0);
    put(b, 0, b_root);
    put(b, 1, b_root + 200.0 * b_left + Eigen::Vector3d(0, 400, 0));
    put(b, 2, b_root - 200.0 * b_left + Eigen::Vector3d(0, 400, 0));
    put(b, 3,
        b_root + 250.0 * b_left + 300.0 * b_forward +
            Eigen::Vector3d(0, raise(std::max(0, t - s.lag)), 0));
  }
  return {a, b};
}

std::vector<NamedPair> synthetic_pairs(const Synthetic& s, int count, int frames = 150) {
  std::vector<NamedPair> pairs;
  for (int i = 0; i < count; ++i) {
    auto [a, b] = synthetic_pair(s, frames, 1.7 * i, 100 + static_cast<std::uint64_t>(i));
    pairs.push_back({"pair " + std::to_string(i), TrainingPair{a, b}});
  }
  return pairs;
}

ResponseChoiceOptions small_grid() {
  ResponseChoiceOptions o;
  o.states = {4};
  o.dims = 3;
  o.neighbour_counts = {1, 10};
  o.base.hmm.baum_welch.max_iterations = 10;
  o.try_trellis = false;
  o.try_within_state = false;
  return o;
}

TEST(ResponseChoice, ARigidPartnerIsAnsweredInTheRelativeFrame) {
  const auto pairs = synthetic_pairs({true, 0}, 4);
  const ResponseChoice choice = choose_response_model(pairs, {0, 1, 2, 3}, small_grid());
  EXPECT_EQ(choice.model.parts().frame, CoordinateFrame::Body) << choice.chosen;
  EXPECT_EQ(choice.folds, 4);
  // room/relative × k 1, 10 × lags 0, 1 s: 8 candidates, each scored.
  EXPECT_EQ(choice.scores.size(), 8u);
  for (const auto& s : choice.scores) EXPECT_TRUE(std::isfinite(s.inner_error_mm)) << s.name;
}

TEST(ResponseChoice, ALatePartnerIsAnsweredWithTheLag) {
  // B raises its hand one second after A; with A's pose 1 s earlier in the distance the
  // neighbours find the frames where A was where it is now... and then B's hand is right.
  Synthetic s;
  s.rigid = false;
  s.lag = 30;
  const auto pairs = synthetic_pairs(s, 3, 240);
  ResponseChoiceOptions o = small_grid();
  o.frames = {CoordinateFrame::Room};
  const ResponseChoice choice = choose_response_model(pairs, {0, 1, 2}, o);
  EXPECT_EQ(recorded_response_options(choice.model).neighbours.lag_frames, 30) << choice.chosen;
}

TEST(ResponseChoice, OneRecordingIsCutIntoBlocksAndThreadsDoNotChangeTheChoice) {
  Synthetic s;
  s.rigid = false;
  auto pairs = synthetic_pairs(s, 1, 240);
  ResponseChoiceOptions o = small_grid();
  o.threads = 1;
  const ResponseChoice one = choose_response_model(pairs, {0}, o);
  o.threads = 2;
  const ResponseChoice two = choose_response_model(pairs, {0}, o);
  EXPECT_EQ(one.folds, o.blocks);
  EXPECT_EQ(one.chosen, two.chosen);
  ASSERT_EQ(one.scores.size(), two.scores.size());
  for (std::size_t i = 0; i < one.scores.size(); ++i)
    EXPECT_EQ(one.scores[i].inner_error_mm, two.scores[i].inner_error_mm) << one.scores[i].name;
  EXPECT_EQ(one.model.to_json().dump(), two.model.to_json().dump());
}

TEST(ResponseChoice, TheChoiceIsRecordedAndSurvivesTheModelFile) {
  const auto pairs = synthetic_pairs({true, 0}, 2);
  const ResponseChoice choice = choose_response_model(pairs, {0, 1}, small_grid());
  const auto& sel = choice.model.parts().selection;
  ASSERT_TRUE(sel.is_object());
  EXPECT_EQ(sel.at("chosen").get<std::string>(), choice.chosen);
  EXPECT_EQ(sel.at("candidates").size(), choice.scores.size());
  EXPECT_EQ(sel.at("knn_baseline_k").get<int>(), choice.knn_baseline_k);
  test::TempDir dir;
  const auto path = (dir / "m.duet").string();
  choice.model.save(path);
  const DualHmm loaded = DualHmm::load(path);
  EXPECT_EQ(loaded.parts().selection, sel);
  EXPECT_EQ(to_json(recorded_response_options(loaded)), to_json(choice.response));
  // A model without recorded settings (as older files) is answered the thesis's way.
  DualHmmParts parts = loaded.parts();
  parts.response = nullptr;
  parts.selection = nullptr;
  const DualHmm old(std::move(parts));
  EXPECT_EQ(recorded_response_options(old).synthesis, SynthesisKind::Trellis);
  EXPECT_EQ(knn_baseline_k(old), 10);
}

TEST(ResponseChoice, NeighbourMeansStreamAsTheyDoInBatch) {
  const auto pairs = synthetic_pairs({true, 0}, 2);
  ResponseChoiceOptions o = small_grid();
  o.lag_seconds = {0.5};
  o.try_within_state = true;
  const ResponseChoice choice = choose_response_model(pairs, {0, 1}, o);
  const auto test = synthetic_pair({true, 0}, 90, 0.4, 999);
  for (const DecoderKind kind : {DecoderKind::Standard, DecoderKind::Windowed}) {
    ResponseOptions options = choice.response;
    options.decoder.kind = kind;
    options.neighbours.within_state = true;
    const ResponseResult batch = respond(choice.model, test.first, options);
    ResponseStream stream(choice.model, options);
    Eigen::MatrixXd streamed(batch.b.frames(), batch.b.positions_mm.cols());
    Eigen::Index got = 0;
    auto keep = [&](const std::vector<GeneratedFrame>& out) {
      for (const auto& g : out) {
        streamed.row(g.frame) = g.pose_mm.transpose();
        ++got;
      }
    };
    for (Eigen::Index t = 0; t < test.first.frames(); ++t)
      keep(stream.push(test.first.positions_mm.row(t).transpose()));
    keep(stream.finish());
    EXPECT_EQ(got, batch.b.frames());
    EXPECT_EQ(streamed, batch.b.positions_mm);
  }
}

TEST(ResponseOptionsJson, RoundTripsAndRefusesBadValuesByName) {
  ResponseOptions o;
  o.decoder.kind = DecoderKind::Windowed;
  o.decoder.latency_cap = 3;
  o.neighbours.k = 7;
  o.neighbours.lag_frames = 12;
  o.neighbours.within_state = true;
  o.smoothing.weights = {1.0, 1.0, 1.0};
  const ResponseOptions back = response_options_from_json(to_json(o), "test");
  EXPECT_EQ(to_json(back), to_json(o));
  EXPECT_EQ(back.decoder.latency_cap, 3);
  // Missing keys take the defaults.
  EXPECT_EQ(to_json(response_options_from_json(nlohmann::json::object(), "test")),
            to_json(ResponseOptions{}));
  try {
    response_options_from_json({{"neighbours", {{"k", 0}}}}, "m.duet");
    FAIL() << "no throw";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("k must be ≥ 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(response_options_from_json({{"synthesis", "bogus"}}, "m.duet"), ParseError);
  EXPECT_THROW(response_options_from_json({{"window", "ten"}}, "m.duet"), ParseError);
}

TEST(ResponseOverrides, ChangeOnlyWhatIsGiven) {
  ResponseOptions base;
  base.neighbours.k = 80;
  base.decoder.latency_cap = 2;
  base.smoothing.weights = {1.0, 1.0, 1.0};
  ResponseOverrides o;
  o.neighbours = 5;
  o.latency_cap = -1;  // removes the cap
  const ResponseOptions r = with_overrides(base, o);
  EXPECT_EQ(r.neighbours.k, 5);
  EXPECT_FALSE(r.decoder.latency_cap.has_value());
  EXPECT_EQ(r.smoothing.weights, base.smoothing.weights);
  EXPECT_EQ(r.decoder.kind, base.decoder.kind);
  EXPECT_EQ(to_json(with_overrides(base, {})), to_json(base));
  ResponseOverrides bad;
  bad.window = 1;
  bad.neighbours = 0;
  try {
    with_overrides(base, bad);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("k must be ≥ 1"), std::string::npos) << m;
    EXPECT_NE(m.find("window"), std::string::npos) << m;
  }
}

// Each part's problems carry the part's name; the neighbours' own are in the usual form.
TEST(ResponseOptions, ProblemsNameTheirPart) {
  EXPECT_TRUE(ResponseOptions{}.problems().empty());
  NeighbourOptions n;
  n.k = 0;
  n.lag_frames = -1;
  n.lag_weight = std::numeric_limits<double>::infinity();
  EXPECT_EQ(n.problems(),
            (std::vector<std::string>{"k must be ≥ 1, got 0", "lag_frames must be ≥ 0, got -1",
                                      "lag_weight must be finite and > 0, got inf"}));
  EXPECT_THROW(n.validate(), InvalidArgument);
  ResponseOptions o;
  o.neighbours.k = 0;
  o.trellis.smoothness_weight = -1.0;
  o.decoder.latency_cap = -2;
  EXPECT_EQ(o.problems(),
            (std::vector<std::string>{"decoder: latency cap must be ≥ 0 frames, got -2",
                                      "trellis: smoothness weight must be ≥ 0, got -1",
                                      "neighbours: k must be ≥ 1, got 0"}));
  try {
    o.validate();
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("invalid response options: decoder: latency cap", 0), 0u)
        << e.what();
  }
}

TEST(ResponseChoice, OverridesAreParsedFromTheirSpellingWithEveryBadNameListed) {
  ResponseOverrideText text;
  text.decoder = "windowed";
  text.window_start = "middle";
  text.synthesis = "trellis";
  text.trellis = "thesis";
  text.smoothing = "1, 2,1";
  text.window = 7;
  std::vector<std::string> problems;
  const ResponseOverrides o = parse_response_overrides(text, problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(o.decoder, DecoderKind::Windowed);
  EXPECT_EQ(o.window_start, WindowStart::Middle);
  EXPECT_EQ(o.synthesis, SynthesisKind::Trellis);
  EXPECT_EQ(o.trellis, TrellisRule::Thesis);
  EXPECT_EQ(o.smoothing_weights, (std::vector<double>{1.0, 2.0, 1.0}));
  EXPECT_EQ(o.window, 7);
  EXPECT_FALSE(o.neighbours.has_value());
  text = {};
  text.smoothing = "none";
  EXPECT_EQ(parse_response_overrides(text, problems).smoothing_weights, std::vector<double>{1.0});
  text = {};
  text.decoder = "viterbi";
  text.window_start = "first";
  text.smoothing = "1,x";
  parse_response_overrides(text, problems);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_NE(problems[0].find("viterbi"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("first"), std::string::npos) << problems[1];
  EXPECT_NE(problems[2].find("'x'"), std::string::npos) << problems[2];
  EXPECT_EQ(parse_window_start(to_string(WindowStart::Middle)), WindowStart::Middle);
  EXPECT_EQ(parse_window_start(to_string(WindowStart::ModelPrior)), WindowStart::ModelPrior);
}

TEST(ResponseChoice, BadOptionsAreListedTogether) {
  ResponseChoiceOptions o;
  o.states = {0};
  o.neighbour_counts = {};
  o.blocks = 1;
  try {
    o.validate();
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("response choice: ", 0), 0u) << m;
    EXPECT_NE(m.find("states must be ≥ 1"), std::string::npos) << m;
    EXPECT_NE(m.find("neighbour counts must not be empty"), std::string::npos) << m;
    EXPECT_NE(m.find("blocks must be ≥ 2"), std::string::npos) << m;
  }
  EXPECT_THROW(choose_response_model({}, {}, small_grid()), InvalidArgument);
}

}  // namespace
}  // namespace duet
