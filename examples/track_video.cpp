// Tracking through duet's library: a body-frame motion model of one CMU walk (18_01), footage of
// another person's walk (19_01) rendered as silhouettes through a known camera, tracked frame by
// frame with the annealed particle filter; the 20 estimated body vertices are written as pose CSV
// and compared with the rendered truth. Usage: track_video CMU_FOLDER OUT.csv [FRAMES]
#include <cstdio>
#include <cstdlib>
#include <duet/duet.hpp>

namespace {

// A CMU trial without its T-pose frame, in mm at 30 frames/s.
duet::MotionClip read_trial(const std::filesystem::path& path) {
  duet::ReadOptions read;
  read.mm_per_unit = duet::kCmuUnitMm;
  return duet::resample(duet::slice_frames(duet::read_motion(path, read).clip, 1), 30.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: track_video CMU_FOLDER OUT.csv [FRAMES]\n");
    return 2;
  }
  const std::filesystem::path cmu = argv[1];
  const long frames = argc == 4 ? std::atol(argv[3]) : 10;
  try {
    duet::MotionModelOptions options;
    options.frame = duet::PoseFrame::Body;  // the tracker's prior: poses without place or heading
    options.eigenspace.energy = 0.97;       // at 90 % one walk keeps too few components to walk
    options.hmm.states = 8;
    duet::MotionModel model = duet::train_motion_model({read_trial(cmu / "18_01.bvh")}, options);

    // The walk moved to the origin facing +Z, seen from 4 m at 45°.
    duet::MotionClip walk = duet::slice_frames(read_trial(cmu / "19_01.bvh"), 0, frames);
    walk = duet::transformed(walk, duet::normalising_transform(walk));
    const duet::MotionClip truth =
        duet::body_vertices(walk, *duet::find_vertex_mapping(walk.point_names));
    const duet::Camera camera = duet::look_at_camera(
        320, 240, 300.0, Eigen::Vector3d(2830, 1500, 2830), Eigen::Vector3d(0, 900, 0));
    const duet::BodyRenderer renderer(camera);

    duet::BodyTracker tracker(camera, std::move(model), {});
    duet::MotionClip estimate;  // all 20 vertices, NaN where the model's mapping lacks one
    for (const auto name : duet::body_vertex_names()) estimate.point_names.emplace_back(name);
    estimate.fps = truth.fps;
    estimate.positions_mm.resize(truth.frames(), 3 * duet::kBodyVertexCount);
    for (Eigen::Index f = 0; f < truth.frames(); ++f) {
      const auto cones =
          duet::body_cones(duet::body_vertex_matrix(truth, f), tracker.options().body_size);
      const duet::TrackingObservation observation =
          duet::make_observation(cv::Mat(), renderer.silhouette(cones));
      // Started from the true first pose, as `duet eval track` does (state_from_silhouette
      // guesses one from the mask alone).
      if (f == 0) tracker.initialise(tracker.state_from_pose(walk.positions_mm.row(0).transpose()));
      const duet::TrackedFrame tracked = tracker.track(observation);
      estimate.positions_mm.row(f) = Eigen::Map<const Eigen::RowVectorXd>(
          tracked.vertices_mm.data(), 3 * duet::kBodyVertexCount);
    }
    duet::write_pose_csv(argv[2], estimate);
    const Eigen::VectorXd error_mm = duet::mean_vertex_error_mm(estimate, truth);
    std::printf("%ld frames tracked into %s, mean vertex error %.0f mm\n",
                static_cast<long>(estimate.frames()), argv[2], error_mm.mean());
  } catch (const duet::Error& e) {
    std::fprintf(stderr, "track_video: %s\n", e.what());
    return 1;
  }
  return 0;
}
