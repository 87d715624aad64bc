#include "duet/decode/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"

namespace duet {

std::vector<DecoderSetting> evaluation_settings(const ResponseOptions& base, int capped_latency) {
  auto with = [&base](DecoderKind kind, std::optional<int> cap) {
    ResponseOptions o = base;
    o.decoder.kind = kind;
    o.decoder.latency_cap = cap;
    return o;
  };
  return {{"standard", with(DecoderKind::Standard, std::nullopt)},
          {"windowed", with(DecoderKind::Windowed, std::nullopt)},
          {"online", with(DecoderKind::Online, std::nullopt)},
          {fmt::format("online_cap{}", capped_latency), with(DecoderKind::Online, capped_latency)}};
}

ErrorCurve error_curve(const MotionClip& generated, const MotionClip& truth) {
  if (generated.point_names != truth.point_names) {
    throw InvalidArgument(
        fmt::format("evaluation: the true B has other points than the model's B ({} against {})",
                    truth.point_names.size(), generated.point_names.size()));
  }
  ErrorCurve curve;
  curve.per_frame_error_mm = per_frame_error_mm(generated.positions_mm, truth.positions_mm);
  curve.mean_error_mm = curve.per_frame_error_mm.size() > 0 ? curve.per_frame_error_mm.mean() : 0.0;
  return curve;
}

PairEvaluation evaluate_pair(const DualHmm& model, const NamedPair& test,
                             const std::vector<DecoderSetting>& settings) {
  PairEvaluation result;
  result.name = test.name;
  result.frames = test.pair.a.frames();
  const DecoderEvaluation* standard = nullptr;
  const DecoderEvaluation* online = nullptr;
  result.decoders.reserve(settings.size());
  for (const DecoderSetting& setting : settings) {
    ResponseResult generated = respond(model, test.pair.a, setting.options);
    result.decoders.push_back({setting.name, error_curve(generated.b, test.pair.b),
                               std::move(generated.states), std::move(generated.latency_frames)});
    const DecoderOptions& d = setting.options.decoder;
    if (d.kind == DecoderKind::Standard) standard = &result.decoders.back();
    if (d.kind == DecoderKind::Online && !d.latency_cap) online = &result.decoders.back();
  }
  result.online_path_equals_offline =
      standard != nullptr && online != nullptr && standard->states == online->states;
  result.mean_pose_baseline = error_curve(mean_pose_baseline(model, test.pair.a), test.pair.b);
  result.nearest_neighbour_baseline =
      error_curve(nearest_neighbour_baseline(model, test.pair.a), test.pair.b);
  return result;
}

double pooled_mean_error_mm(const std::vector<PairEvaluation>& pairs, const std::string& name) {
  double sum = 0.0;
  Eigen::Index frames = 0;
  for (const PairEvaluation& pair : pairs) {
    const ErrorCurve* curve = nullptr;
    if (name == "mean_pose") curve = &pair.mean_pose_baseline;
    if (name == "nearest_neighbour") curve = &pair.nearest_neighbour_baseline;
    for (const DecoderEvaluation& d : pair.decoders) {
      if (d.name == name) curve = &d.error;
    }
    if (curve == nullptr)
      throw InvalidArgument(fmt::format("evaluation: no setting '{}' in '{}'", name, pair.name));
    sum += curve->per_frame_error_mm.sum();
    frames += curve->per_frame_error_mm.size();
  }
  return frames > 0 ? sum / static_cast<double>(frames) : 0.0;
}

std::pair<TrainingPair, TrainingPair> split_pair(const TrainingPair& pair, Eigen::Index split) {
  const Eigen::Index frames = std::min(pair.a.frames(), pair.b.frames());
  if (split <= 0 || split >= frames) {
    throw InvalidArgument(fmt::format(
        "evaluation: split frame {} must lie inside the pair's {} frames", split, frames));
  }
  return {TrainingPair{slice_frames(pair.a, 0, split), slice_frames(pair.b, 0, split)},
          TrainingPair{slice_frames(pair.a, split, frames - split),
                       slice_frames(pair.b, split, frames - split)}};
}

}  // namespace duet
