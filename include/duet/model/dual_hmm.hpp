// The dual-input HMM of a pair (A, B) — the character's response model (thesis §6.2.2):
// λ_B by Baum–Welch on B's reduced poses; A's Gaussians from the same γ (eqs. 6.2.3–6.2.4);
// training pairs clustered per state by least Mahalanobis distance under λ_B; room or A-relative
// coordinates (docs/model.md §Dual HMM). Saved as model files of kind "dual".
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "duet/body/body_frame.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/motion_clip.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/emission.hpp"
#include "duet/model/gaussian_hmm.hpp"

namespace duet {

/// Where the model's poses live (CoordinateFrame, body_frame.hpp). Room: the clips' own world
/// frame (after any scene normalisation the caller did). Body ("relative" in files and flags): at
/// every frame both people are expressed in A's body frame of that frame, so the model learns
/// where B is relative to A; outputs are mapped back.
/// "room" | "relative" (also "body"); InvalidArgument otherwise.
CoordinateFrame parse_response_frame(const std::string& name);
/// "room" | "relative": the pair model's spelling of a coordinate frame.
std::string response_frame_name(CoordinateFrame frame);

/// One time-aligned training pair: A (the input person) and B (the character), same frame
/// count and rate; every pair has the same point names per person. No NaN (fill gaps first).
struct TrainingPair {
  MotionClip a;
  MotionClip b;
};

/// Training copies of the pairs turned half a circle about the vertical axis through the pair's
/// midpoint (the mean ground position of A's and B's points over the recording): A stands where B
/// stood, facing the other way, and B answers from where A stood. An interaction does not depend
/// on which side of the room each person takes, but a room-frame model only knows the sides its
/// training pairs took: where they all stood one way round, a new person who stands the other way
/// is answered from the wrong side of the room. `Missing` adds the copy of a pair only where no
/// training pair's A, at any frame, stood within half that pair's mean A–B distance of where the
/// copy's A stands at any frame (the training pairs do not already cover the layout; in a pull,
/// where both people travel, the turned A walks where the recorded A walked, and is left out);
/// `All` adds every copy; `None` trains on the pairs as given. Only the Room frame uses them (in
/// the Relative frame a copy is the pair itself). The copies join the training frames that the
/// neighbour synthesis searches; the eigenspaces, λ and the states' clusters are learnt from the
/// recorded pairs alone (the trellis stays the thesis's model of the pairs as given).
enum class TurnedCopies { None, Missing, All };
/// "none" | "missing" | "all"; InvalidArgument otherwise.
TurnedCopies parse_turned_copies(const std::string& name);
std::string to_string(TurnedCopies copies);

/// `pair` turned half a circle about the vertical axis through its midpoint (see TurnedCopies).
TrainingPair turned_copy(const TrainingPair& pair);
/// `pairs` followed by the turned copies `which` asks for, in the pairs' order.
std::vector<TrainingPair> with_turned_copies(const std::vector<TrainingPair>& pairs,
                                             TurnedCopies which);

struct DualHmmOptions {
  /// λ_B's size, covariance, initialisation and Baum–Welch options (also used for Σ_A's
  /// covariance type and floor).
  GaussianHmmOptions hmm;
  EigenspaceOptions eigenspace;
  /// One eigenspace over A's and B's frames pooled (thesis §6.5.1; needs A and B to have the same
  /// number of points) or one each.
  bool pooled_eigenspace = true;
  CoordinateFrame frame = CoordinateFrame::Room;
  BodyFrameSpec body_frame;
  TurnedCopies turned_copies = TurnedCopies::Missing;

  /// Every problem: those of `hmm` and `eigenspace` (named as there, no prefix) and the body
  /// frame's heading_frames ≥ 1 ("body frame heading_frames must be ≥ 1, got 0").
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument "dual HMM: …" listing every problem.
  void validate() const;
};

/// Everything a DualHmm holds; also how a hand-set model is built (tests).
///
/// Layout: N training frames = all pairs concatenated in order. `a_reduced` N × k_A and
/// `b_reduced` N × k_B are the frames in the eigenspaces; `b_frames` N × 3P_B the full-space B
/// poses in the model's frame (mm), `a_frames` N × 3P_A A's (for the nearest-neighbour baseline,
/// which must not depend on how many dimensions the model keeps; a hand-set model or an older
/// file may leave it empty: it is then rebuilt from `a_reduced`); `next_frame(t)` is t + 1 within
/// the same pair, t itself at a pair's last frame; `clusters[i]` lists the training frames (indices
/// into those rows) of state i, never empty. `mean_b_pose` (3P_B, model frame, mm) is B's mean
/// training pose. The first `recorded_frames` training frames are the recorded pairs', the rest
/// turned copies (TurnedCopies; 0 in a hand-set model or an older file: all are recorded); the
/// baselines and `mean_b_pose` use the recorded frames only. λ: `initial` π (n), `transition` A(i,
/// j) = P(j at t + 1 | i at t), `emission_b` Σ_B, μ_B (k_B-dimensional), `emission_a` μ_A, Σ_A
/// (k_A-dimensional).
struct DualHmmParts {
  std::vector<std::string> point_names_a, point_names_b;
  double fps = 30.0;
  CoordinateFrame frame = CoordinateFrame::Room;
  BodyFrameSpec body_frame;
  bool pooled_eigenspace = true;
  Eigenspace eigenspace_a, eigenspace_b;
  Eigen::VectorXd initial;
  Eigen::MatrixXd transition;
  GaussianEmission emission_a, emission_b;
  Eigen::MatrixXd a_reduced, b_reduced, b_frames, a_frames;
  Eigen::VectorXi next_frame;
  std::vector<std::vector<Eigen::Index>> clusters;
  Eigen::VectorXd mean_b_pose;
  Eigen::Index recorded_frames = 0;
  /// How the model answers by default, recorded by the choice that trained it (the decode
  /// stage's ResponseOptions as JSON; null: none recorded, as in older files), and that choice
  /// with every candidate's inner score (null: none). Kept as JSON because the response's
  /// options live in the stage above.
  nlohmann::json response;
  nlohmann::json selection;
};

/// What training did: λ_B's Baum–Welch history and notes (e.g. a state whose Mahalanobis
/// cluster was empty and was given its most probable frame).
struct DualHmmReport {
  BaumWelchReport baum_welch;
  int turned_copies = 0;  ///< turned copies of training pairs added (TurnedCopies)
  std::vector<std::string> warnings;
};

/// The trained response model. Invariants: every part's sizes agree (checked on construction);
/// A and B share π, A and the states.
class DualHmm {
 public:
  DualHmm() = default;
  /// Throws DimensionError / InvalidArgument when the parts disagree.
  explicit DualHmm(DualHmmParts parts);

  /// Trains on pairs (thesis §6.2). Throws InvalidArgument (options, mismatched pairs or point
  /// names), NumericalError (too few frames, NaN).
  static DualHmm train(const std::vector<TrainingPair>& pairs, const DualHmmOptions& options,
                       DualHmmReport* report = nullptr);

  const DualHmmParts& parts() const { return p_; }
  Eigen::Index states() const { return p_.initial.size(); }
  Eigen::Index dims_a() const { return p_.eigenspace_a.dims(); }
  Eigen::Index dims_b() const { return p_.eigenspace_b.dims(); }
  Eigen::VectorXd log_initial() const;
  Eigen::MatrixXd log_transition() const;

  /// Checks that `a` has the model's A points (same names, same order) and no NaN; throws
  /// DimensionError (count) or InvalidArgument (names, naming the first mismatch).
  void check_input(const MotionClip& a) const;
  /// A's frame `frame` in the model's frame (full pose) and the transform used (identity in
  /// Room). The pose is A's full vector after body_from_room.
  Eigen::VectorXd a_in_model_frame(const MotionClip& a, Eigen::Index frame,
                                   SceneTransform* model_from_room) const;

  /// Records how the model answers by default and the choice that trained it (see
  /// DualHmmParts::response and selection).
  void record_choice(nlohmann::json response, nlohmann::json selection);

  /// The training frame `lag` frames before `t` within t's training recording (its first frame
  /// when the recording starts later).
  Eigen::Index earlier_frame(Eigen::Index t, Eigen::Index lag) const;

  /// {"type": "dual_hmm", …every part}. from_json throws ParseError naming `source` and key.
  nlohmann::json to_json() const;
  static DualHmm from_json(const nlohmann::json& j, const std::string& source = "model");
  /// Model files of kind "dual" (atomic write; ParseError on a wrong kind).
  void save(const std::string& path) const;
  static DualHmm load(const std::string& path);

 private:
  DualHmmParts p_;
  Eigen::VectorXi recording_start_;  // per training frame, the first frame of its recording
};

}  // namespace duet
