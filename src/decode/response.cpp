#include "duet/decode/response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "duet/io/error.hpp"

namespace duet {

void validate(const ResponseOptions& options) {
  std::vector<std::string> problems;
  for (auto check : {+[](const ResponseOptions& o) { validate(o.decoder); },
                     +[](const ResponseOptions& o) { validate(o.trellis); },
                     +[](const ResponseOptions& o) { validate(o.smoothing); }}) {
    try {
      check(options);
    } catch (const InvalidArgument& e) {
      problems.emplace_back(e.what());
    }
  }
  if (!problems.empty()) {
    std::string message;
    for (const auto& p : problems) message += (message.empty() ? "" : "; ") + p;
    throw InvalidArgument(message);
  }
}

namespace {
// Room pose of a model-frame pose, given the model_from_room transform of its input frame.
Eigen::VectorXd to_room(const DualHmm& model, const Eigen::Ref<const Eigen::VectorXd>& pose,
                        const SceneTransform& model_from_room) {
  if (model.parts().frame == ResponseFrame::Room) return pose;
  return transformed_pose(pose, model_from_room.inverse());
}
}  // namespace

ResponseStream::ResponseStream(const DualHmm& model, const ResponseOptions& options)
    : model_(&model),
      options_((validate(options), options)),
      decoder_(make_decoder(options.decoder, model.log_initial(), model.log_transition())),
      trellis_(model, options.trellis),
      smoother_(options.smoothing) {
  one_frame_.point_names = model.parts().point_names_a;
  one_frame_.fps = model.parts().fps;
  one_frame_.positions_mm.resize(0, 3 * static_cast<Eigen::Index>(one_frame_.point_names.size()));
  emission_row_.resize(1, model.states());
}

ResponseStream::~ResponseStream() = default;

std::vector<GeneratedFrame> ResponseStream::push(
    const Eigen::Ref<const Eigen::VectorXd>& a_pose_mm) {
  const auto& p = model_->parts();
  if (a_pose_mm.size() != one_frame_.positions_mm.cols())
    throw DimensionError(fmt::format("respond: A frame {} values (3 × the model's {} A points)",
                                     pushed_, p.point_names_a.size()),
                         one_frame_.positions_mm.cols(), a_pose_mm.size());
  for (Eigen::Index c = 0; c < a_pose_mm.size(); ++c)
    if (!std::isfinite(a_pose_mm(c)))
      throw NumericalError(fmt::format("respond: A frame {} point '{}' {} is not finite", pushed_,
                                       p.point_names_a[static_cast<std::size_t>(c / 3)],
                                       "xyz"[c % 3]));
  // The relative frame's heading looks back over heading_frames frames (this one included):
  // keep that many of A's latest frames, oldest first.
  const Eigen::Index history =
      p.frame == ResponseFrame::Relative ? std::max(1, p.body_frame.heading_frames) : 1;
  Eigen::MatrixXd& recent = one_frame_.positions_mm;
  if (recent.rows() < std::min<Eigen::Index>(history, pushed_ + 1)) {
    recent.conservativeResize(recent.rows() + 1, Eigen::NoChange);
  } else if (recent.rows() > 1) {
    recent.topRows(recent.rows() - 1) = recent.bottomRows(recent.rows() - 1).eval();
  }
  recent.row(recent.rows() - 1) = a_pose_mm.transpose();
  SceneTransform tr;
  const Eigen::VectorXd in_model = model_->a_in_model_frame(one_frame_, recent.rows() - 1, &tr);
  const Eigen::VectorXd reduced = p.eigenspace_a.project(in_model);
  p.emission_a.log_likelihoods(reduced.transpose(), emission_row_);
  a_reduced_.push_back(reduced);
  model_from_room_.push_back(tr);
  ++pushed_;
  decided_.clear();
  decoder_->push(emission_row_.row(0).transpose(), decided_);
  std::vector<GeneratedFrame> out;
  take_decisions(out, false);
  return out;
}

std::vector<GeneratedFrame> ResponseStream::finish() {
  decided_.clear();
  decoder_->finish(decided_);
  std::vector<GeneratedFrame> out;
  take_decisions(out, true);
  for (auto& pose : smoother_.finish()) {
    const std::size_t k = static_cast<std::size_t>(smoothed_ - base_);
    out.push_back({smoothed_, to_room(*model_, pose, model_from_room_[k]), states_[k], items_[k],
                   pushed_ - 1 - smoothed_});
    ++smoothed_;
  }
  return out;
}

void ResponseStream::take_decisions(std::vector<GeneratedFrame>& out, bool finishing) {
  if (decided_.empty()) return;
  const Eigen::Index first = decided_.front().frame;
  std::vector<Eigen::Index> items;
  if (options_.decoder.kind == DecoderKind::Standard && finishing) {
    Eigen::VectorXi states(static_cast<Eigen::Index>(decided_.size()));
    Eigen::MatrixXd inputs(states.size(), model_->dims_a());
    for (std::size_t k = 0; k < decided_.size(); ++k) {
      states(static_cast<Eigen::Index>(k)) = decided_[k].state;
      inputs.row(static_cast<Eigen::Index>(k)) =
          a_reduced_[static_cast<std::size_t>(decided_[k].frame - base_)].transpose();
    }
    items = trellis_.solve(states, inputs);
  } else {
    for (const auto& d : decided_)
      items.push_back(
          trellis_.push(d.state, a_reduced_[static_cast<std::size_t>(d.frame - base_)]));
  }
  for (std::size_t k = 0; k < decided_.size(); ++k)
    synthesise(first + static_cast<Eigen::Index>(k), decided_[k].state, items[k], out);
}

void ResponseStream::synthesise(Eigen::Index frame, int state, Eigen::Index item,
                                std::vector<GeneratedFrame>& out) {
  const auto& p = model_->parts();
  (void)frame;
  states_.push_back(state);
  items_.push_back(item);
  const Eigen::VectorXd pose = options_.reconstruct_reduced
                                   ? p.eigenspace_b.reconstruct(p.b_reduced.row(item).transpose())
                                   : Eigen::VectorXd(p.b_frames.row(item).transpose());
  if (auto smoothed = smoother_.push(pose)) {
    const std::size_t k = static_cast<std::size_t>(smoothed_ - base_);
    out.push_back({smoothed_, to_room(*model_, *smoothed, model_from_room_[k]), states_[k],
                   items_[k], pushed_ - 1 - smoothed_});
    ++smoothed_;
  }
  // Frames the smoother can no longer reach (look-back of its taps) are dropped.
  const Eigen::Index keep_from =
      smoothed_ - static_cast<Eigen::Index>(options_.smoothing.weights.size());
  while (base_ < keep_from) {
    a_reduced_.pop_front();
    model_from_room_.pop_front();
    states_.pop_front();
    items_.pop_front();
    ++base_;
  }
}

ResponseResult respond(const DualHmm& model, const MotionClip& a, const ResponseOptions& options) {
  model.check_input(a);
  if (a.frames() == 0) throw InvalidArgument("respond: the input A has no frames");
  ResponseStream stream(model, options);
  ResponseResult result;
  result.b.point_names = model.parts().point_names_b;
  result.b.fps = a.fps;
  result.b.positions_mm.resize(a.frames(),
                               3 * static_cast<Eigen::Index>(result.b.point_names.size()));
  auto keep = [&result](const std::vector<GeneratedFrame>& frames) {
    for (const auto& g : frames) {
      result.b.positions_mm.row(g.frame) = g.pose_mm.transpose();
      result.states.push_back(g.state);
      result.training_frames.push_back(g.training_frame);
      result.latency_frames.push_back(g.latency_frames);
    }
  };
  for (Eigen::Index t = 0; t < a.frames(); ++t)
    keep(stream.push(a.positions_mm.row(t).transpose()));
  keep(stream.finish());
  return result;
}

Eigen::VectorXd per_frame_error_mm(const Eigen::Ref<const Eigen::MatrixXd>& generated,
                                   const Eigen::Ref<const Eigen::MatrixXd>& truth) {
  if (generated.rows() != truth.rows())
    throw DimensionError("error: frames", truth.rows(), generated.rows());
  if (generated.cols() != truth.cols() || truth.cols() % 3 != 0)
    throw DimensionError("error: values per frame", truth.cols(), generated.cols());
  const Eigen::Index points = truth.cols() / 3;
  Eigen::VectorXd error(truth.rows());
  for (Eigen::Index t = 0; t < truth.rows(); ++t) {
    double sum = 0.0;
    for (Eigen::Index q = 0; q < points; ++q)
      sum += (generated.row(t).segment<3>(3 * q) - truth.row(t).segment<3>(3 * q)).norm();
    error(t) = sum / static_cast<double>(points);
  }
  return error;
}

namespace {
// Shared by both baselines: one model-frame B pose per input frame, mapped to the room.
template <typename ChooseModelPose>
MotionClip baseline(const DualHmm& model, const MotionClip& a, ChooseModelPose choose) {
  model.check_input(a);
  MotionClip b;
  b.point_names = model.parts().point_names_b;
  b.fps = a.fps;
  b.positions_mm.resize(a.frames(), 3 * static_cast<Eigen::Index>(b.point_names.size()));
  for (Eigen::Index t = 0; t < a.frames(); ++t) {
    SceneTransform tr;
    const Eigen::VectorXd in_model = model.a_in_model_frame(a, t, &tr);
    b.positions_mm.row(t) = to_room(model, choose(in_model), tr).transpose();
  }
  return b;
}
}  // namespace

MotionClip mean_pose_baseline(const DualHmm& model, const MotionClip& a) {
  return baseline(model, a, [&model](const Eigen::VectorXd&) { return model.parts().mean_b_pose; });
}

MotionClip nearest_neighbour_baseline(const DualHmm& model, const MotionClip& a) {
  const auto& p = model.parts();
  // In A's full pose space (model frame): the baseline must not get weaker or stronger with the
  // number of dimensions the model keeps.
  return baseline(model, a, [&p](const Eigen::VectorXd& in_model) {
    Eigen::Index best = 0;
    (p.a_frames.rowwise() - in_model.transpose()).rowwise().squaredNorm().minCoeff(&best);
    return Eigen::VectorXd(p.b_frames.row(best).transpose());
  });
}

}  // namespace duet
