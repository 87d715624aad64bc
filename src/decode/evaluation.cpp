#include "duet/decode/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/parallel.hpp"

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

CandidateSelection select_by_inner_cross_validation(
    const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
    const std::vector<ResponseCandidate>& candidates, int capped_latency, int threads) {
  if (groups.size() != pairs.size())
    throw InvalidArgument(fmt::format("inner cross-validation: {} groups for {} training pairs",
                                      groups.size(), pairs.size()));
  std::vector<int> distinct = groups;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 2)
    throw InvalidArgument(fmt::format(
        "inner cross-validation needs training pairs from at least 2 groups (pairs of people), "
        "got {}",
        distinct.size()));
  if (candidates.empty()) throw InvalidArgument("inner cross-validation: no candidates");

  CandidateSelection selection;
  selection.scores.resize(candidates.size());
  parallel_for(candidates.size(), resolve_thread_count(threads), [&](std::size_t c, int) {
    const ResponseCandidate& candidate = candidates[c];
    const std::vector<DecoderSetting> settings =
        evaluation_settings(candidate.response, capped_latency);
    std::vector<PairEvaluation> held_out;
    for (const int group : distinct) {
      std::vector<TrainingPair> train;
      std::vector<const NamedPair*> test;
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        if (groups[i] == group) {
          test.push_back(&pairs[i]);
        } else {
          train.push_back(pairs[i].pair);
        }
      }
      DualHmm model;
      try {
        model = DualHmm::train(train, candidate.training);
      } catch (const Error& e) {
        throw InvalidArgument(
            fmt::format("inner cross-validation, candidate {}, without group {}: {}",
                        candidate.name, group, e.what()));
      }
      for (const NamedPair* t : test) held_out.push_back(evaluate_pair(model, *t, settings));
    }
    double score = 0.0;
    for (const DecoderSetting& setting : settings)
      score += pooled_mean_error_mm(held_out, setting.name);
    selection.scores[c] = {candidate.name, score / static_cast<double>(settings.size())};
  });
  for (std::size_t c = 1; c < candidates.size(); ++c) {
    if (selection.scores[c].inner_error_mm < selection.scores[selection.chosen].inner_error_mm)
      selection.chosen = c;
  }
  return selection;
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
