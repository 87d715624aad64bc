// Inverse kinematics onto a skeleton (docs/body.md §Inverse kinematics): per frame,
// Levenberg–Marquardt (Eigen's unsupported MINPACK port) over every channel, with an analytic
// Jacobian.
//
// Why analytic: the derivative of a point with respect to a rotation channel is ω × (p − joint)
// and with respect to a translation channel the channel's world direction, both read off the one
// forward-kinematics pass that the residual needs anyway. A forward-difference Jacobian would need
// channel_count + 1 passes (97 for the CMU skeleton) per iteration and loses about half the
// digits, which shows as extra iterations near the solution.
#include "duet/body/skeleton_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/NonLinearOptimization>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

int axis_of(Channel c) {
  switch (c) {
    case Channel::Xposition:
    case Channel::Xrotation:
      return 0;
    case Channel::Yposition:
    case Channel::Yrotation:
      return 1;
    case Channel::Zposition:
    case Channel::Zrotation:
      return 2;
  }
  return 0;
}

bool is_rotation(Channel c) {
  return c == Channel::Xrotation || c == Channel::Yrotation || c == Channel::Zrotation;
}

Eigen::Matrix3d elementary_rotation(int axis, double angle_deg) {
  return Eigen::AngleAxisd(angle_deg * kRadiansPerDegree, Eigen::Vector3d::Unit(axis))
      .toRotationMatrix();
}

// One frame's least-squares problem, in the form Eigen's LevenbergMarquardt wants: residuals
// are 3 per matched target point (zero rows where the target is missing this frame) followed by
// one regulariser row per channel, so the sizes never change from frame to frame.
class FrameProblem {
 public:
  using Scalar = double;

  FrameProblem(const Skeleton& skeleton, double mm_per_unit, std::vector<int> target_joints,
               Eigen::VectorXd sqrt_weights, const SkeletonFitOptions& options)
      : skeleton_(skeleton),
        mm_per_unit_(mm_per_unit),
        target_joints_(std::move(target_joints)),
        sqrt_weights_(std::move(sqrt_weights)),
        channels_(skeleton.channel_count()),
        rotation_(skeleton.joints.size()),
        position_(skeleton.joints.size()),
        channel_direction_(channels_) {
    const std::vector<int> first = skeleton.channel_offsets();
    channel_joint_.resize(static_cast<std::size_t>(channels_));
    channel_is_rotation_.resize(static_cast<std::size_t>(channels_));
    regulariser_ = Eigen::VectorXd(channels_);
    for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
      const auto& joint = skeleton.joints[j];
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const auto c = static_cast<std::size_t>(first[j]) + k;
        channel_joint_[c] = static_cast<int>(j);
        channel_is_rotation_[c] = is_rotation(joint.channels[k]);
        regulariser_(static_cast<Eigen::Index>(c)) =
            channel_is_rotation_[c] ? options.rotation_smoothness_mm_per_degree
                                    : options.translation_smoothness * mm_per_unit;
      }
    }
    first_channel_ = first;
    targets_mm_ = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(target_joints_.size()));
    present_.assign(target_joints_.size(), false);
    anchor_ = Eigen::VectorXd::Zero(channels_);
  }

  int inputs() const { return channels_; }
  int values() const { return 3 * static_cast<int>(target_joints_.size()) + channels_; }

  /// Sets this frame's targets (NaN columns are missing) and the regulariser's anchor.
  void set_frame(const Eigen::Ref<const Eigen::Matrix3Xd>& targets_mm,
                 const Eigen::Ref<const Eigen::VectorXd>& anchor) {
    targets_mm_ = targets_mm;
    for (std::size_t i = 0; i < target_joints_.size(); ++i) {
      present_[i] = targets_mm.col(static_cast<Eigen::Index>(i)).allFinite() &&
                    sqrt_weights_(static_cast<Eigen::Index>(i)) > 0.0;
    }
    anchor_ = anchor;
  }
  int present_count() const {
    return static_cast<int>(std::count(present_.begin(), present_.end(), true));
  }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& residual) const {
    pose(x);
    residual.resize(values());
    for (std::size_t i = 0; i < target_joints_.size(); ++i) {
      const auto row = 3 * static_cast<Eigen::Index>(i);
      if (!present_[i]) {
        residual.segment<3>(row).setZero();
        continue;
      }
      residual.segment<3>(row) =
          sqrt_weights_(static_cast<Eigen::Index>(i)) *
          (mm_per_unit_ * position_[static_cast<std::size_t>(target_joints_[i])] -
           targets_mm_.col(static_cast<Eigen::Index>(i)));
    }
    residual.tail(channels_) = regulariser_.cwiseProduct(x - anchor_);
    return 0;
  }

  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jacobian) const {
    pose(x);
    jacobian.setZero(values(), channels_);
    for (std::size_t i = 0; i < target_joints_.size(); ++i) {
      if (!present_[i]) continue;
      const auto row = 3 * static_cast<Eigen::Index>(i);
      const double w = sqrt_weights_(static_cast<Eigen::Index>(i));
      const Eigen::Vector3d& p = position_[static_cast<std::size_t>(target_joints_[i])];
      // Every channel of the point's own joint and of its ancestors moves it.
      for (int j = target_joints_[i]; j >= 0;
           j = skeleton_.joints[static_cast<std::size_t>(j)].parent) {
        const auto& joint = skeleton_.joints[static_cast<std::size_t>(j)];
        const Eigen::Vector3d lever = p - position_[static_cast<std::size_t>(j)];
        for (std::size_t k = 0; k < joint.channels.size(); ++k) {
          const int c = first_channel_[static_cast<std::size_t>(j)] + static_cast<int>(k);
          const Eigen::Vector3d& d = channel_direction_[static_cast<std::size_t>(c)];
          const Eigen::Vector3d derivative =
              channel_is_rotation_[static_cast<std::size_t>(c)]
                  ? Eigen::Vector3d(kRadiansPerDegree * mm_per_unit_ * d.cross(lever))
                  : Eigen::Vector3d(mm_per_unit_ * d);
          jacobian.block<3, 1>(row, c) = w * derivative;
        }
      }
    }
    jacobian.bottomRows(channels_).diagonal() = regulariser_;
    return 0;
  }

 private:
  // Forward kinematics of one frame as skeleton.cpp defines it (translations added to the
  // offset in the parent's frame, rotations right-multiplied in listed order, conjugated by the
  // bone axis), also keeping each channel's world direction for the Jacobian: a translation
  // channel moves along the parent's axis, a rotation channel turns about the axis it has after
  // the rotations listed before it.
  void pose(const Eigen::VectorXd& x) const {
    for (std::size_t j = 0; j < skeleton_.joints.size(); ++j) {
      const Joint& joint = skeleton_.joints[j];
      const bool root = joint.parent < 0;
      const Eigen::Matrix3d parent_rotation =
          root ? Eigen::Matrix3d::Identity() : rotation_[static_cast<std::size_t>(joint.parent)];
      const Eigen::Matrix3d frame = parent_rotation * joint.axis;
      Eigen::Vector3d translation = joint.offset;
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const auto c = static_cast<std::size_t>(first_channel_[j]) + k;
        const int axis = axis_of(joint.channels[k]);
        const double v = x(static_cast<Eigen::Index>(c));
        if (is_rotation(joint.channels[k])) {
          channel_direction_[c] = (frame * local).col(axis);
          local = local * elementary_rotation(axis, v);
        } else {
          channel_direction_[c] = parent_rotation.col(axis);
          translation(axis) += v;
        }
      }
      const Eigen::Matrix3d conjugated = joint.axis * local * joint.axis.transpose();
      if (root) {
        position_[j] = translation;
        rotation_[j] = conjugated;
      } else {
        const auto parent = static_cast<std::size_t>(joint.parent);
        position_[j] = position_[parent] + rotation_[parent] * translation;
        rotation_[j] = rotation_[parent] * conjugated;
      }
    }
  }

  const Skeleton& skeleton_;
  double mm_per_unit_;
  std::vector<int> target_joints_;
  Eigen::VectorXd sqrt_weights_;
  int channels_;
  std::vector<int> first_channel_;
  std::vector<int> channel_joint_;
  std::vector<bool> channel_is_rotation_;
  Eigen::VectorXd regulariser_;
  Eigen::Matrix3Xd targets_mm_;
  std::vector<bool> present_;
  Eigen::VectorXd anchor_;
  // Scratch written by pose(): world rotation and position (source units) of every joint.
  mutable std::vector<Eigen::Matrix3d> rotation_;
  mutable std::vector<Eigen::Vector3d> position_;
  mutable std::vector<Eigen::Vector3d> channel_direction_;
};

// RMS over the frame's usable targets of the position residual (the regulariser rows excluded).
double frame_rms_mm(const FrameProblem& problem, const Eigen::VectorXd& x, int present) {
  Eigen::VectorXd residual;
  problem(x, residual);
  return std::sqrt(residual.head(problem.values() - problem.inputs()).squaredNorm() / present);
}

std::string some_names(const std::vector<std::string>& names) {
  std::string text;
  const std::size_t shown = std::min<std::size_t>(names.size(), 6);
  for (std::size_t i = 0; i < shown; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > shown) text += fmt::format(", … ({} in all)", names.size());
  return text;
}

// The rest pose with the root turned and moved so that it best matches the first frame's
// targets in the least-squares rigid sense. Only done where the root has three translation
// channels and three rotation channels about three different axes; otherwise the rest pose.
Eigen::VectorXd rigid_start(const Skeleton& skeleton, double mm_per_unit,
                            const std::vector<int>& target_joints,
                            const Eigen::Matrix3Xd& targets_mm, const std::vector<bool>& usable) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(skeleton.channel_count());
  const Joint& root = skeleton.joints.front();
  int translation_channel[3] = {-1, -1, -1};
  std::vector<int> rotation_axes, rotation_channel;
  for (std::size_t k = 0; k < root.channels.size(); ++k) {
    const int axis = axis_of(root.channels[k]);
    if (is_rotation(root.channels[k])) {
      rotation_axes.push_back(axis);
      rotation_channel.push_back(static_cast<int>(k));
    } else {
      translation_channel[axis] = static_cast<int>(k);
    }
  }
  if (rotation_axes.size() != 3 || rotation_axes[0] == rotation_axes[1] ||
      rotation_axes[1] == rotation_axes[2] || rotation_axes[0] == rotation_axes[2] ||
      translation_channel[0] < 0 || translation_channel[1] < 0 || translation_channel[2] < 0) {
    return x;
  }
  // Rest-pose positions (mm) of the usable targets: channels zero, so only offsets.
  std::vector<Eigen::Vector3d> rest(skeleton.joints.size());
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    rest[j] = joint.offset + (joint.parent < 0 ? Eigen::Vector3d::Zero()
                                               : rest[static_cast<std::size_t>(joint.parent)]);
  }
  std::vector<Eigen::Index> used;
  for (std::size_t i = 0; i < target_joints.size(); ++i) {
    if (usable[i]) used.push_back(static_cast<Eigen::Index>(i));
  }
  if (used.size() < 3) return x;
  Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(used.size()));
  Eigen::Matrix3Xd to(3, static_cast<Eigen::Index>(used.size()));
  for (std::size_t u = 0; u < used.size(); ++u) {
    from.col(static_cast<Eigen::Index>(u)) =
        mm_per_unit *
        rest[static_cast<std::size_t>(target_joints[static_cast<std::size_t>(used[u])])];
    to.col(static_cast<Eigen::Index>(u)) = targets_mm.col(used[u]);
  }
  const Eigen::Matrix4d transform = Eigen::umeyama(from, to, false);
  const Eigen::Matrix3d world = transform.topLeftCorner<3, 3>();
  if (!world.allFinite() || std::abs(world.determinant() - 1.0) > 1e-6) return x;
  // World rotation of the root = axis · R(channels) · axisᵀ; posed point p = (o + τ) + R (rest −
  // o).
  const Eigen::Matrix3d channels_rotation = root.axis.transpose() * world * root.axis;
  const Eigen::Vector3d angles =
      channels_rotation.eulerAngles(rotation_axes[0], rotation_axes[1], rotation_axes[2]);
  const int first = 0;  // the root's channels come first in a frame row
  for (int r = 0; r < 3; ++r) {
    x(first + rotation_channel[static_cast<std::size_t>(r)]) = angles(r) / kRadiansPerDegree;
  }
  const Eigen::Vector3d offset_mm = mm_per_unit * root.offset;
  const Eigen::Vector3d tau_mm = transform.topRightCorner<3, 1>() + world * offset_mm - offset_mm;
  for (int axis = 0; axis < 3; ++axis)
    x(first + translation_channel[axis]) = tau_mm(axis) / mm_per_unit;
  return x;
}

}  // namespace

std::vector<std::string> SkeletonFitOptions::problems() const {
  std::vector<std::string> p;
  for (const auto& [name, weight] : point_weights)
    if (!(weight >= 0.0) || !std::isfinite(weight))
      p.push_back(fmt::format("weight of point '{}' must be ≥ 0, got {}", name, weight));
  if (!(rotation_smoothness_mm_per_degree > 0.0) ||
      !std::isfinite(rotation_smoothness_mm_per_degree))
    p.push_back(fmt::format("rotation smoothness must be positive, got {}",
                            rotation_smoothness_mm_per_degree));
  if (!(translation_smoothness > 0.0) || !std::isfinite(translation_smoothness))
    p.push_back(
        fmt::format("translation smoothness must be positive, got {}", translation_smoothness));
  if (max_evaluations < 1)
    p.push_back(fmt::format("max_evaluations must be ≥ 1, got {}", max_evaluations));
  if (!(tolerance > 0.0)) p.push_back(fmt::format("tolerance must be positive, got {}", tolerance));
  if (refinement_passes < 0)
    p.push_back(fmt::format("refinement_passes must be ≥ 0, got {}", refinement_passes));
  if (!(refine_above_rms_mm >= 0.0))
    p.push_back(fmt::format("refine_above_rms_mm must be ≥ 0, got {}", refine_above_rms_mm));
  if (initial_channels.size() != 0 && !initial_channels.allFinite())
    p.emplace_back("initial channels must be finite");
  return p;
}

void SkeletonFitOptions::validate() const { throw_problems("skeleton fit options", problems()); }

SkeletalMotion fit_skeleton(const Skeleton& skeleton, double mm_per_unit, const MotionClip& targets,
                            const SkeletonFitOptions& options, SkeletonFitReport* report,
                            const std::string& targets_name) {
  validate(targets, targets_name);
  std::vector<std::string> problems;
  if (skeleton.joints.empty()) problems.push_back("the skeleton has no joints");
  if (!(mm_per_unit > 0.0) || !std::isfinite(mm_per_unit))
    problems.push_back(fmt::format("mm_per_unit must be positive, got {}", mm_per_unit));
  for (std::string& problem : options.problems()) problems.push_back(std::move(problem));
  const int channels = skeleton.channel_count();
  if (options.initial_channels.size() != 0 && options.initial_channels.size() != channels)
    problems.push_back(fmt::format("initial channels: {} values for a skeleton of {} channels",
                                   options.initial_channels.size(), channels));
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    if (skeleton.joints[j].parent >= static_cast<int>(j) ||
        (j > 0 && skeleton.joints[j].parent < 0)) {
      problems.push_back(
          fmt::format("joint '{}' has parent {}: one root first, parents before "
                      "children",
                      skeleton.joints[j].name, skeleton.joints[j].parent));
    }
  }

  // Which target points are joints, with their weights.
  std::vector<int> target_joints;
  std::vector<Eigen::Index> target_points;
  std::vector<double> weights;
  std::vector<std::string> matched, ignored;
  for (Eigen::Index p = 0; p < targets.points(); ++p) {
    const std::string& name = targets.point_names[static_cast<std::size_t>(p)];
    const int joint = skeleton.index_of(name);
    if (joint < 0) {
      ignored.push_back(name);
      continue;
    }
    double weight = 1.0;
    if (const auto it = options.point_weights.find(name); it != options.point_weights.end()) {
      weight = it->second;
    }
    target_joints.push_back(joint);
    target_points.push_back(p);
    weights.push_back(weight);
    matched.push_back(name);
  }
  for (const auto& [name, weight] : options.point_weights) {
    if (std::find(matched.begin(), matched.end(), name) == matched.end())
      problems.push_back(fmt::format(
          "a weight is given for '{}', which is not a target point that names a joint", name));
  }
  if (matched.empty() && !skeleton.joints.empty()) {
    std::vector<std::string> joint_names;
    for (const Joint& joint : skeleton.joints) joint_names.push_back(joint.name);
    problems.push_back(
        fmt::format("none of its {} points names a joint of the skeleton (points: {}; joints: {})",
                    targets.points(), some_names(targets.point_names), some_names(joint_names)));
  }
  if (!problems.empty()) {
    std::string message = fmt::format("skeleton fit of {}:", targets_name);
    for (std::size_t i = 0; i < problems.size(); ++i) message += (i ? "; " : " ") + problems[i];
    throw InvalidArgument(message);
  }

  Eigen::VectorXd sqrt_weights(static_cast<Eigen::Index>(weights.size()));
  for (std::size_t i = 0; i < weights.size(); ++i)
    sqrt_weights(static_cast<Eigen::Index>(i)) = std::sqrt(weights[i]);
  FrameProblem problem(skeleton, mm_per_unit, target_joints, sqrt_weights, options);

  const Eigen::Index frames = targets.frames();
  const auto matched_count = static_cast<Eigen::Index>(target_joints.size());
  auto frame_targets = [&](Eigen::Index f) {
    Eigen::Matrix3Xd t(3, matched_count);
    for (Eigen::Index i = 0; i < matched_count; ++i)
      t.col(i) = targets.point(f, target_points[static_cast<std::size_t>(i)]);
    return t;
  };

  SkeletalMotion result;
  result.skeleton = skeleton;
  result.fps = targets.fps;
  result.mm_per_unit = mm_per_unit;
  result.channel_values.resize(frames, channels);
  Eigen::VectorXi iterations = Eigen::VectorXi::Zero(frames);

  Eigen::VectorXd x;
  if (options.initial_channels.size() != 0) {
    x = options.initial_channels;
  } else {
    // The first frame with any usable target places the root.
    x = Eigen::VectorXd::Zero(channels);
    for (Eigen::Index f = 0; f < frames; ++f) {
      const Eigen::Matrix3Xd t = frame_targets(f);
      std::vector<bool> usable(target_joints.size());
      bool any = false;
      for (std::size_t i = 0; i < usable.size(); ++i) {
        usable[i] = t.col(static_cast<Eigen::Index>(i)).allFinite() && weights[i] > 0.0;
        any = any || usable[i];
      }
      if (any) {
        x = rigid_start(skeleton, mm_per_unit, target_joints, t, usable);
        break;
      }
    }
  }

  auto solve = [&](Eigen::VectorXd& solution) {
    Eigen::LevenbergMarquardt<FrameProblem> lm(problem);
    lm.parameters.maxfev = options.max_evaluations;
    lm.parameters.xtol = options.tolerance;
    lm.parameters.ftol = options.tolerance;
    const auto status = lm.minimize(solution);
    if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters) {
      throw NumericalError(
          fmt::format("skeleton fit of {}: the solver refused its input", targets_name));
    }
    return static_cast<int>(lm.iter);
  };

  bool first_solved = false;
  for (Eigen::Index f = 0; f < frames; ++f) {
    const Eigen::Matrix3Xd t = frame_targets(f);
    problem.set_frame(t, x);
    const int present = problem.present_count();
    if (present > 0) {
      Eigen::VectorXd solution = x;
      iterations(f) = solve(solution);
      // The regulariser pulls every channel toward the anchor by about s²/(J² + s²) of the
      // frame's change, which matters only after a large jump (the first frame, which starts
      // from a guess; CMU's T-pose frame followed by the capture). Then solve again anchored at
      // the answer: the pull shrinks by that factor each pass, while a channel no target sees
      // stays exactly where it was (its answer is its anchor).
      for (int pass = 0; pass < options.refinement_passes; ++pass) {
        if (first_solved && frame_rms_mm(problem, solution, present) <= options.refine_above_rms_mm)
          break;
        first_solved = true;
        problem.set_frame(t, solution);
        iterations(f) += solve(solution);
      }
      first_solved = true;
      if (!solution.allFinite()) {
        throw NumericalError(fmt::format(
            "skeleton fit of {}: frame {} gave non-finite joint angles", targets_name, f));
      }
      x = solution;
    }
    result.channel_values.row(f) = x.transpose();
  }

  if (report != nullptr) {
    SkeletonFitReport r;
    r.matched_points = matched;
    r.ignored_points = ignored;
    r.iterations = iterations;
    r.rms_mm = Eigen::VectorXd::Constant(frames, std::numeric_limits<double>::quiet_NaN());
    r.points_used = Eigen::VectorXi::Zero(frames);
    // Measured through the library's own forward kinematics, not the solver's copy of it.
    const MotionClip fitted = forward_kinematics(result);
    double rms_sum = 0.0;
    int rms_frames = 0;
    for (Eigen::Index f = 0; f < frames; ++f) {
      double squares = 0.0;
      int used = 0;
      for (Eigen::Index i = 0; i < matched_count; ++i) {
        const Eigen::Vector3d target = targets.point(f, target_points[static_cast<std::size_t>(i)]);
        if (!target.allFinite() || !(weights[static_cast<std::size_t>(i)] > 0.0)) continue;
        const double d =
            (fitted.point(f, target_joints[static_cast<std::size_t>(i)]) - target).norm();
        squares += d * d;
        r.max_point_error_mm = std::max(r.max_point_error_mm, d);
        ++used;
      }
      r.points_used(f) = used;
      if (used == 0) {
        ++r.frames_without_targets;
        continue;
      }
      r.rms_mm(f) = std::sqrt(squares / used);
      rms_sum += r.rms_mm(f);
      ++rms_frames;
      r.max_rms_mm = std::max(r.max_rms_mm, r.rms_mm(f));
    }
    r.mean_rms_mm = rms_frames > 0 ? rms_sum / rms_frames : 0.0;
    *report = std::move(r);
  }
  return result;
}

}  // namespace duet
