#include "duet/model/motion_model.hpp"

#include <fmt/format.h>

#include "duet/io/error.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/model_file.hpp"

namespace duet {

nlohmann::json MotionModel::to_json() const {
  return {{"points", points},
          {"fps", fps},
          {"pose_frame", to_string(frame)},
          {"eigenspace", eigenspace.to_json()},
          {"hmm", hmm.to_json()},
          {"training", training}};
}

MotionModel MotionModel::from_json(const nlohmann::json& body, const std::string& source) {
  for (const char* key : {"points", "fps", "eigenspace", "hmm"}) {
    if (!body.contains(key)) {
      throw ParseError(source, FileLocation::nowhere(),
                       fmt::format("motion model has no '{}'", key));
    }
  }
  MotionModel model;
  try {
    model.points = body.at("points").get<std::vector<std::string>>();
    model.fps = body.at("fps").get<double>();
    model.frame = parse_coordinate_frame(body.value("pose_frame", std::string("room")));
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(source, FileLocation::nowhere(),
                     fmt::format("motion model header is malformed: {}", e.what()));
  } catch (const InvalidArgument& e) {
    throw ParseError(source, FileLocation::nowhere(), e.what());
  }
  model.eigenspace = Eigenspace::from_json(body.at("eigenspace"), source);
  model.hmm = GaussianHmm::from_json(body.at("hmm"), source);
  model.training = body.value("training", nlohmann::json::object());
  if (model.eigenspace.input_dims() != 3 * static_cast<Eigen::Index>(model.points.size())) {
    throw ParseError(source, FileLocation::nowhere(),
                     fmt::format("eigenspace has {} input dimensions for {} points",
                                 model.eigenspace.input_dims(), model.points.size()));
  }
  if (model.hmm.dims() != model.eigenspace.dims()) {
    throw ParseError(source, FileLocation::nowhere(),
                     fmt::format("HMM has {} dimensions, eigenspace keeps {}", model.hmm.dims(),
                                 model.eigenspace.dims()));
  }
  if (!(model.fps > 0.0)) {
    throw ParseError(source, FileLocation::nowhere(), "motion model frame rate must be positive");
  }
  return model;
}

Eigen::MatrixXd poses_in_frame(const MotionClip& clip, CoordinateFrame frame) {
  if (frame == CoordinateFrame::Room) return clip.positions_mm;
  Eigen::MatrixXd out(clip.frames(), clip.positions_mm.cols());
  for (Eigen::Index f = 0; f < clip.frames(); ++f) {
    const SceneTransform body_from_world = body_from_room(clip, f, BodyFrameSpec{});
    out.row(f) =
        transformed_pose(clip.positions_mm.row(f).transpose(), body_from_world).transpose();
  }
  return out;
}

FittedEigenspace fit_eigenspace(const std::vector<MotionClip>& clips, CoordinateFrame frame,
                                const EigenspaceOptions& options) {
  if (clips.empty()) throw InvalidArgument("motion model: no training clips");
  const MotionClip& first = clips.front();
  std::vector<Eigen::MatrixXd> poses;
  Eigen::Index total = 0;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    if (clips[i].point_names != first.point_names) {
      throw InvalidArgument(fmt::format("motion model: clip {} has other points than clip 0", i));
    }
    if (std::abs(clips[i].fps - first.fps) > 1e-6 * first.fps) {
      throw InvalidArgument(fmt::format("motion model: clip {} is at {} fps, clip 0 at {} fps", i,
                                        clips[i].fps, first.fps));
    }
    poses.push_back(poses_in_frame(clips[i], frame));
    total += poses.back().rows();
  }
  Eigen::MatrixXd pooled(total, first.positions_mm.cols());
  Eigen::Index row = 0;
  for (const auto& p : poses) {
    pooled.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  FittedEigenspace fitted;
  fitted.points = first.point_names;
  fitted.fps = first.fps;
  fitted.frame = frame;
  fitted.eigenspace = Eigenspace::fit(pooled, options);
  fitted.sequences.reserve(poses.size());
  for (const auto& p : poses) fitted.sequences.push_back(fitted.eigenspace.project_frames(p));
  return fitted;
}

std::vector<std::string> MotionModelOptions::problems() const {
  std::vector<std::string> p = eigenspace.problems();
  for (std::string& problem : hmm.problems()) p.push_back(std::move(problem));
  return p;
}

void MotionModelOptions::validate() const { throw_problems("motion model options", problems()); }

MotionModel train_motion_model(const std::vector<MotionClip>& clips,
                               const MotionModelOptions& options, BaumWelchReport* report) {
  options.validate();
  FittedEigenspace fitted = fit_eigenspace(clips, options.frame, options.eigenspace);
  MotionModel model;
  model.points = std::move(fitted.points);
  model.fps = fitted.fps;
  model.frame = fitted.frame;
  model.eigenspace = std::move(fitted.eigenspace);
  model.hmm = GaussianHmm::train(fitted.sequences, options.hmm, report);
  return model;
}

void save_motion_model(const std::filesystem::path& path, const MotionModel& model) {
  write_model_file(path, "hmm", model.to_json());
}

MotionModel load_motion_model(const std::filesystem::path& path) {
  const ModelFileContents contents = read_model_file(path);
  if (contents.kind == "hmm") return MotionModel::from_json(contents.body, path.string());
  if (contents.kind == "combined" && contents.body.contains("hmm_model")) {
    return MotionModel::from_json(contents.body.at("hmm_model"), path.string());
  }
  throw ParseError(
      path.string(), FileLocation::nowhere(),
      fmt::format("expected a motion model (kind 'hmm'), found kind '{}'", contents.kind));
}

}  // namespace duet
