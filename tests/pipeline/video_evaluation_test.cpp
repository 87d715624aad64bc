// Scoring tracked people against MOTChallenge truth: the IoU and the ground error worked by hand,
// the first region grown from the box, every bad option named; and the whole evaluation on the
// rendered CMU walk (truth made from the walk's own pelvis and silhouette boxes), which must
// score it closely and give the same bytes on one thread and on two.
#include "duet/pipeline/video_evaluation.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "duet/body/body_model.hpp"
#include "duet/io/error.hpp"
#include "rendered_walk.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

namespace fs = std::filesystem;

TEST(BoxIou, BoxPairsByHand) {
  // Two 10 × 10 boxes offset by (5, 5): they share 5 × 5 = 25 of 100 + 100 − 25 = 175.
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {5, 5, 10, 10}), 25.0 / 175.0);
  // 4 × 4 inside 10 × 10: 16 / 100.
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {2, 2, 4, 4}), 0.16);
  // x 100–120, y 50–110 against x 103–125, y 60–110: overlap 17 × 50 = 850 of
  // 1200 + 1100 − 850 = 1450.
  EXPECT_DOUBLE_EQ(box_iou({100, 50, 20, 60}, {103, 60, 22, 50}), 850.0 / 1450.0);
  EXPECT_DOUBLE_EQ(box_iou({1, 2, 3, 4}, {1, 2, 3, 4}), 1.0);
  EXPECT_EQ(box_iou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);  // touching edges share no area
  EXPECT_EQ(box_iou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);    // an empty box
}

TEST(GroundError, PetsMetresAgainstDuetMillimetresByHand) {
  // PETS (x, y, z) = (1, 2, 0) m is duet (1000, 0, −2000) mm (duet = (x, z, −y)). A pelvis at
  // (1300, 950, −2400) mm stands 300 mm and 400 mm off on the floor: 0.5 m, its height ignored.
  EXPECT_NEAR(
      ground_error({1300.0, 950.0, -2400.0}, {1.0, 2.0, 0.0}, duet_from_tsai_world(), 1000.0), 0.5,
      1e-12);
  // The truth's own height (z up) is ignored too.
  EXPECT_NEAR(ground_error({1000.0, 0.0, -2000.0}, {1.0, 2.0, 0.8}, duet_from_tsai_world(), 1000.0),
              0.0, 1e-12);
  // Truth in millimetres in duet's own world: 3-4-5.
  EXPECT_NEAR(ground_error({3.0, 7.0, 4.0}, {0.0, 0.0, 0.0}, Eigen::Matrix3d::Identity(), 1.0), 5.0,
              1e-12);
}

TEST(GroundError, AnnotatedFeetBackProjectedLandOnTheAnnotatedGroundPositions) {
  // The truth's own check (data/README.md): the bottom centre of each PETS box, back-projected
  // onto the floor through View_001.xml, lands within 0.12 m (median) of its x, y. Through
  // duet's import of the calibration and ground_error's axis mapping the same must hold; a
  // wrong axis or sign gives metres. 0.15 m leaves room for the import's distortion fit.
  DUET_REQUIRE_DATA("pets2009-gt/gt-dev.txt");
  DUET_REQUIRE_DATA("calib/pets2009_view001/View_001.xml");
  const Camera camera =
      import_tsai_camera(test::data_dir() / "calib/pets2009_view001/View_001.xml");
  const MotTruth truth = read_mot_truth(test::data_dir() / "pets2009-gt/gt-dev.txt");
  std::vector<double> errors;
  for (const MotBox& b : truth.boxes) {
    const Eigen::Vector2d feet(b.left_px + 0.5 * b.width_px, b.top_px + b.height_px);
    errors.push_back(
        ground_error(camera.pixel_to_plane(feet), {b.x, b.y, b.z}, duet_from_tsai_world(), 1000.0));
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.15);  // measured 0.121
}

TEST(GrownRegion, GrowsAboutTheCentreAndClips) {
  // 20 × 60 grown 30 %: 3 px more each side in x, 9 px in y.
  EXPECT_EQ(grown_region({100, 50, 20, 60}, 0.3, 768, 576), cv::Rect(97, 41, 26, 78));
  // Fractions round outwards: 31.03 × 75.17 at (499, 158) grown 30 %: ±4.65, ±11.28 px.
  EXPECT_EQ(grown_region({499, 158, 31.03, 75.17}, 0.3, 768, 576), cv::Rect(494, 146, 41, 99));
  EXPECT_EQ(grown_region({0, 0, 20, 20}, 1.0, 25, 100), cv::Rect(0, 0, 25, 30));
}

TEST(VideoEvaluationOptions, NamesEveryProblem) {
  VideoEvaluationOptions o;
  o.tracking.footage = "x.avi";
  EXPECT_TRUE(o.problems().empty()) << fmt::format("{}", fmt::join(o.problems(), "; "));
  EXPECT_EQ(o.tracking.session.follow_margin, 0.35);
  o.tracking.session.start = GroundStart{};
  o.roi_growth = -1.0;
  o.off_error_m = 0.0;
  o.max_frames = -2;
  o.persons = {3, 3};
  o.duet_from_truth_world = 2.0 * Eigen::Matrix3d::Identity();
  const std::vector<std::string> p = o.problems();
  ASSERT_EQ(p.size(), 6u) << fmt::format("{}", fmt::join(p, "; "));
  EXPECT_NE(p[0].find("start must be empty"), std::string::npos);
  EXPECT_NE(p[1].find("roi_growth"), std::string::npos);
  EXPECT_NE(p[2].find("off_error_m"), std::string::npos);
  EXPECT_NE(p[3].find("max_frames"), std::string::npos);
  EXPECT_NE(p[4].find("rotation"), std::string::npos);
  EXPECT_NE(p[5].find("names 3 twice"), std::string::npos);
  EXPECT_THROW(o.validate(), InvalidArgument);
}

// The rendered walk as a folder of silhouettes, annotated twice (persons 1 and 2, the second
// from frame 3 with its first box flagged ignore) with the walk's own pelvis and boxes.
class EvaluateRenderedWalk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(test::data_dir() / "cmu/18_01.bvh"))
      GTEST_SKIP() << "real data not found: " << test::data_dir() / "cmu/18_01.bvh";
    walk_ = test::rendered_walk(8);
    const int pelvis = 3;
    ASSERT_EQ(body_vertex_names()[pelvis], "pelvis");
    for (std::size_t f = 0; f < walk_.frames.size(); ++f) {
      cv::imwrite((dir_ / fmt::format("{:04}.png", f)).string(), walk_.frames[f]);
      const Eigen::Vector3d p =
          body_vertex_matrix(walk_.truth, static_cast<Eigen::Index>(f)).col(pelvis);
      const Eigen::Vector3d t = duet_from_tsai_world().transpose() * p / 1000.0;
      const cv::Rect& b = walk_.boxes[f];
      const auto line = [&](int id, int flag) {
        return fmt::format("{},{},{},{},{},{},{},{},{},0\n", f + 1, id, b.x, b.y, b.width, b.height,
                           flag, t.x(), t.y());
      };
      truth_text_ += line(1, 1);
      if (f >= 2) truth_text_ += line(2, f == 2 ? 0 : 1);
    }
    truth_ = parse_mot_truth(truth_text_, "walk_gt.txt");
    options_.tracking.footage = dir_.path();
    options_.tracking.silhouettes = true;
    options_.tracking.fps = 30.0;
    options_.tracking.session.tracker.annealing.layers = 3;
    options_.tracking.session.tracker.annealing.particles = 48;
  }
  test::TempDir dir_;
  test::RenderedWalk walk_;
  std::string truth_text_;
  MotTruth truth_;
  VideoEvaluationOptions options_;
};

TEST_F(EvaluateRenderedWalk, ScoresEveryFrameOfEveryStayAndMatchesAtAnyThreadCount) {
  std::vector<long> done;
  options_.threads = 1;
  const VideoEvaluation one = evaluate_video_tracking(walk_.camera, walk_.model, truth_, options_,
                                                      [&](const VideoEvaluationProgress& p) {
                                                        EXPECT_EQ(p.frames_total, 8 + 5);
                                                        done.push_back(p.frames_done);
                                                      });
  EXPECT_EQ(done.back(), 13);
  EXPECT_EQ(one.fps, 30.0);
  EXPECT_EQ(one.fps_source, "video");  // a folder: the option's rate, no seqinfo.ini
  ASSERT_EQ(one.persons.size(), 2u);
  const PersonScore& a = one.persons[0];
  const PersonScore& b = one.persons[1];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.first_frame, 1);
  EXPECT_EQ(a.last_frame, 8);
  EXPECT_EQ(a.scored_frames, 8);
  EXPECT_EQ(b.first_frame, 4);  // frame 3's box is ignored: the stay starts at the next
  EXPECT_EQ(b.scored_frames, 5);
  ASSERT_EQ(b.frames.size(), 5u);
  EXPECT_EQ(b.frames.front().frame, 4);
  EXPECT_EQ(one.scored_frames, 13);
  // The tracker's own body on exact silhouettes, but a found start and a coarse 3 × 48
  // search: 0.15 m mean and 0.3 m worst bound it with room; 1.5 m (the "off" line) is far.
  EXPECT_LT(a.mean_ground_error_m, 0.15);
  EXPECT_LT(a.max_ground_error_m, 0.3);
  EXPECT_EQ(a.frames_off, 0);
  EXPECT_FALSE(a.lost);
  // The body drawn over its own silhouette: boxes that mostly coincide.
  EXPECT_GT(a.mean_iou, 0.6);
  EXPECT_LE(a.mean_iou, 1.0);
  // The summary is the frames' own numbers.
  double sum = 0.0, worst = 0.0;
  for (const ScoredFrame& f : a.frames) {
    sum += f.ground_error_m;
    worst = std::max(worst, f.ground_error_m);
  }
  EXPECT_NEAR(a.mean_ground_error_m, sum / 8.0, 1e-12);
  EXPECT_EQ(a.max_ground_error_m, worst);

  options_.threads = 2;
  const VideoEvaluation two = evaluate_video_tracking(walk_.camera, walk_.model, truth_, options_);
  ASSERT_EQ(two.persons.size(), 2u);
  for (std::size_t p = 0; p < 2; ++p) {
    ASSERT_EQ(two.persons[p].frames.size(), one.persons[p].frames.size());
    for (std::size_t f = 0; f < one.persons[p].frames.size(); ++f) {
      EXPECT_EQ(two.persons[p].frames[f].ground_error_m, one.persons[p].frames[f].ground_error_m);
      EXPECT_EQ(two.persons[p].frames[f].iou, one.persons[p].frames[f].iou);
    }
  }
  EXPECT_EQ(two.mean_ground_error_m, one.mean_ground_error_m);
}

TEST_F(EvaluateRenderedWalk, ChoosesPersonsCutsStaysAndRefusesUnknownIds) {
  options_.persons = {2};
  options_.max_frames = 2;
  const VideoEvaluation e = evaluate_video_tracking(walk_.camera, walk_.model, truth_, options_);
  ASSERT_EQ(e.persons.size(), 1u);
  EXPECT_EQ(e.persons[0].id, 2);
  EXPECT_EQ(e.persons[0].first_frame, 4);
  EXPECT_EQ(e.persons[0].last_frame, 5);
  options_.persons = {2, 9};
  try {
    evaluate_video_tracking(walk_.camera, walk_.model, truth_, options_);
    FAIL();
  } catch (const InvalidArgument& err) {
    EXPECT_NE(std::string(err.what()).find("person 9 is not in the truth"), std::string::npos);
  }
}

}  // namespace
}  // namespace duet
