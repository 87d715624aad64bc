// Tracking through duet's library: a body-frame motion model of one CMU walk (18_01), footage of
// another person's walk (19_01) rendered as silhouettes through a known camera, pushed frame by
// frame into a TrackingSession (the annealed particle filter; the same session `duet track` and
// the live loop run); the 20 estimated body vertices are written as pose CSV and compared with
// the rendered truth. Usage: track_video CMU_FOLDER OUT.csv [FRAMES]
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
    duet::MotionModelOptions prior;
    prior.frame = duet::CoordinateFrame::Body;  // the tracker's prior: poses without place or heading
    prior.eigenspace.energy = 0.97;       // at 90 % one walk keeps too few components to walk
    prior.hmm.states = 8;
    duet::MotionModel model = duet::train_motion_model({read_trial(cmu / "18_01.bvh")}, prior);

    // The walk moved to the origin facing +Z, seen from 4 m at 45°.
    duet::MotionClip walk = duet::slice_frames(read_trial(cmu / "19_01.bvh"), 0, frames);
    walk = duet::transformed(walk, duet::normalising_transform(walk));
    const duet::MotionClip truth =
        duet::body_vertices(walk, *duet::find_vertex_mapping(walk.point_names));
    const duet::Camera camera = duet::look_at_camera(
        320, 240, 300.0, Eigen::Vector3d(2830, 1500, 2830), Eigen::Vector3d(0, 900, 0));
    const duet::BodyRenderer renderer(camera);

    // The frames are silhouettes (no background model), and the person starts where the walk
    // was put, facing +Z, as `duet track --init` would say (without a start the session finds
    // one from the first half second of frames).
    duet::TrackingSessionOptions options;
    options.edges_from_frame = false;
    options.start = duet::GroundStart{0.0, 0.0, 0.0, false};
    duet::TrackingSession session(camera, std::move(model), nullptr, options);
    duet::MotionClip estimate;  // all 20 vertices, NaN where the model's mapping lacks one
    for (const auto name : duet::body_vertex_names()) estimate.point_names.emplace_back(name);
    estimate.fps = truth.fps;
    estimate.positions_mm.resize(truth.frames(), 3 * duet::kBodyVertexCount);
    const auto keep = [&](const std::vector<duet::SessionFrame>& tracked) {
      for (const duet::SessionFrame& f : tracked)
        estimate.positions_mm.row(f.frame) = Eigen::Map<const Eigen::RowVectorXd>(
            f.tracked.vertices_mm.data(), 3 * duet::kBodyVertexCount);
    };
    for (Eigen::Index f = 0; f < truth.frames(); ++f) {
      const auto cones = duet::body_cones(duet::body_vertex_matrix(truth, f),
                                          session.tracker().options().body_size);
      keep(session.push(renderer.silhouette(cones)));
    }
    keep(session.finish());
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
