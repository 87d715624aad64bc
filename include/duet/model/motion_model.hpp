// The motion model of one person as `duet train hmm` writes it (thesis §4.3): the PCA eigenspace,
// the Gaussian HMM on its coefficients, the point names and rate, and the frame the poses were
// expressed in. The tracker loads it as its prior (thesis §5.3.5); `duet score` evaluates it.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "duet/body/body_frame.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/gaussian_hmm.hpp"

namespace duet {

/// Invariants: eigenspace.input_dims() == 3 · points.size(); hmm.dims() == eigenspace.dims().
struct MotionModel {
  std::vector<std::string> points;
  double fps = 30.0;
  CoordinateFrame frame = CoordinateFrame::Room;
  Eigenspace eigenspace;
  GaussianHmm hmm;
  nlohmann::json training;  ///< free-form record of how it was trained (inputs, history, seed)

  nlohmann::json to_json() const;
  static MotionModel from_json(const nlohmann::json& body, const std::string& source);
};

/// The rows of a clip's pose vectors in the given frame: Room leaves them as they are; Body
/// moves every frame to its own body frame (body_from_room in body_frame.hpp: root on the vertical
/// axis, facing +Z). NumericalError when a frame has no heading (aligned hip points).
Eigen::MatrixXd poses_in_frame(const MotionClip& clip, CoordinateFrame frame);

struct MotionModelOptions {
  CoordinateFrame frame = CoordinateFrame::Body;
  EigenspaceOptions eigenspace;
  GaussianHmmOptions hmm;

  /// Every problem of `eigenspace` and of `hmm`, named as there (no prefix).
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "motion model options: …" listing every problem.
  void validate() const;
};

/// A motion model's eigenspace fitted on its own (the first half of train_motion_model, thesis
/// §4.3.1), for models that train their HMM another way (the combined HMM, thesis §7.4).
/// Layout: `sequences[i]` is clip i's poses in `frame`, projected: frames × eigenspace.dims().
struct FittedEigenspace {
  std::vector<std::string> points;
  double fps = 30.0;
  CoordinateFrame frame = CoordinateFrame::Body;
  Eigenspace eigenspace;
  std::vector<Eigen::MatrixXd> sequences;
};

/// Moves every clip to `frame` (poses_in_frame), fits one eigenspace on all their frames pooled
/// and projects each clip. All clips must have the same points (in the same order) and rate:
/// InvalidArgument naming the first clip that differs (or when there are none); Eigenspace::fit's
/// errors otherwise.
FittedEigenspace fit_eigenspace(const std::vector<MotionClip>& clips, CoordinateFrame frame,
                                const EigenspaceOptions& options);

/// fit_eigenspace, then the HMM trained on its sequences.
/// Clips as for fit_eigenspace. `report` receives Baum–Welch's history.
MotionModel train_motion_model(const std::vector<MotionClip>& clips,
                               const MotionModelOptions& options,
                               BaumWelchReport* report = nullptr);

/// Writes a model file of kind "hmm" (atomic).
void save_motion_model(const std::filesystem::path& path, const MotionModel& model);
/// Reads a model file of kind "hmm" (or the "hmm" part of "combined"); ParseError otherwise.
MotionModel load_motion_model(const std::filesystem::path& path);

}  // namespace duet
