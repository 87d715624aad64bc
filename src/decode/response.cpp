#include "duet/decode/response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "duet/io/error.hpp"
#include "duet/io/text_table.hpp"

namespace duet {

std::vector<std::string> NeighbourOptions::problems() const {
  std::vector<std::string> p;
  if (k < 1) p.push_back(fmt::format("k must be ≥ 1, got {}", k));
  if (lag_frames < 0) p.push_back(fmt::format("lag_frames must be ≥ 0, got {}", lag_frames));
  if (!(std::isfinite(lag_weight) && lag_weight > 0.0))
    p.push_back(fmt::format("lag_weight must be finite and > 0, got {}", lag_weight));
  return p;
}

void NeighbourOptions::validate() const { throw_problems("neighbours", problems()); }

std::vector<std::string> ResponseOptions::problems() const {
  std::vector<std::string> p;
  const auto add = [&p](const char* part, const std::vector<std::string>& problems) {
    for (const std::string& problem : problems) p.push_back(fmt::format("{}: {}", part, problem));
  };
  add("decoder", decoder.problems());
  add("trellis", trellis.problems());
  add("smoothing", smoothing.problems());
  add("neighbours", neighbours.problems());
  return p;
}

void ResponseOptions::validate() const { throw_problems("invalid response options", problems()); }

SynthesisKind parse_synthesis_kind(const std::string& name) {
  if (name == "neighbours") return SynthesisKind::Neighbours;
  if (name == "trellis") return SynthesisKind::Trellis;
  if (name == "blend") return SynthesisKind::Blend;
  throw InvalidArgument(
      fmt::format("unknown synthesis '{}': expected neighbours, trellis or blend", name));
}

std::string to_string(SynthesisKind kind) {
  switch (kind) {
    case SynthesisKind::Neighbours:
      return "neighbours";
    case SynthesisKind::Blend:
      return "blend";
    case SynthesisKind::Trellis:
      break;
  }
  return "trellis";
}

nlohmann::json to_json(const ResponseOptions& o) {
  return {{"decoder", to_string(o.decoder.kind)},
          {"window", o.decoder.window},
          {"window_start", to_string(o.decoder.window_start)},
          {"latency_cap", o.decoder.latency_cap ? nlohmann::json(*o.decoder.latency_cap)
                                                : nlohmann::json(nullptr)},
          {"synthesis", to_string(o.synthesis)},
          {"neighbours",
           {{"k", o.neighbours.k},
            {"within_state", o.neighbours.within_state},
            {"lag_frames", o.neighbours.lag_frames},
            {"lag_weight", o.neighbours.lag_weight}}},
          {"trellis",
           {{"rule", to_string(o.trellis.rule)},
            {"smoothness_weight", o.trellis.smoothness_weight},
            {"follow_training_order", o.trellis.follow_training_order}}},
          {"smoothing", {{"weights", o.smoothing.weights}, {"causal", o.smoothing.causal}}},
          {"reconstruct_reduced", o.reconstruct_reduced}};
}

ResponseOptions response_options_from_json(const nlohmann::json& j, const std::string& source) {
  ResponseOptions o;
  auto field = [&](const nlohmann::json& obj, const char* key, auto& target, const char* where) {
    if (!obj.is_object() || !obj.contains(key)) return;
    try {
      obj.at(key).get_to(target);
    } catch (const nlohmann::json::exception&) {
      throw ParseError(source, {},
                       fmt::format("a valid '{}{}' in the response settings", where, key));
    }
  };
  try {
    std::string decoder = to_string(o.decoder.kind), start = "prior", synthesis = "neighbours",
                rule = to_string(o.trellis.rule);
    field(j, "decoder", decoder, "");
    field(j, "window", o.decoder.window, "");
    field(j, "window_start", start, "");
    if (j.contains("latency_cap") && !j.at("latency_cap").is_null()) {
      int cap = 0;
      field(j, "latency_cap", cap, "");
      o.decoder.latency_cap = cap;
    }
    field(j, "synthesis", synthesis, "");
    const nlohmann::json empty = nlohmann::json::object();
    const auto& n = j.contains("neighbours") ? j.at("neighbours") : empty;
    field(n, "k", o.neighbours.k, "neighbours.");
    field(n, "within_state", o.neighbours.within_state, "neighbours.");
    field(n, "lag_frames", o.neighbours.lag_frames, "neighbours.");
    field(n, "lag_weight", o.neighbours.lag_weight, "neighbours.");
    const auto& t = j.contains("trellis") ? j.at("trellis") : empty;
    field(t, "rule", rule, "trellis.");
    field(t, "smoothness_weight", o.trellis.smoothness_weight, "trellis.");
    field(t, "follow_training_order", o.trellis.follow_training_order, "trellis.");
    const auto& sm = j.contains("smoothing") ? j.at("smoothing") : empty;
    field(sm, "weights", o.smoothing.weights, "smoothing.");
    field(sm, "causal", o.smoothing.causal, "smoothing.");
    field(j, "reconstruct_reduced", o.reconstruct_reduced, "");
    o.decoder.kind = parse_decoder_kind(decoder);
    o.decoder.window_start = parse_window_start(start);
    o.synthesis = parse_synthesis_kind(synthesis);
    o.trellis.rule = parse_trellis_rule(rule);
    o.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(source, {}, fmt::format("valid response settings ({})", e.what()));
  }
  return o;
}

std::vector<double> parse_smoothing_weights(const std::string& text) {
  if (text == "0" || text == "none") return {1.0};
  std::vector<double> weights;
  for (const auto field : text_table::split_fields(text, ',')) {
    double w = 0.0;
    if (!text_table::parse_double(field, w))
      throw InvalidArgument(
          fmt::format("smoothing weight '{}' is not a number (in '{}')", field, text));
    weights.push_back(w);
  }
  return weights;
}

ResponseOverrides parse_response_overrides(const ResponseOverrideText& text,
                                           std::vector<std::string>& problems) {
  ResponseOverrides o;
  // Each name is parsed on its own, so that one wrong name does not hide another.
  auto parse = [&](const char* key, const std::optional<std::string>& name, auto parser,
                   auto& target) {
    if (!name) return;
    try {
      target = parser(*name);
    } catch (const InvalidArgument& e) {
      problems.push_back(fmt::format("{}: {}", key, e.what()));
    }
  };
  parse("decoder", text.decoder, parse_decoder_kind, o.decoder);
  parse("window start", text.window_start, parse_window_start, o.window_start);
  parse("synthesis", text.synthesis, parse_synthesis_kind, o.synthesis);
  parse("trellis", text.trellis, parse_trellis_rule, o.trellis);
  parse("smoothing", text.smoothing, parse_smoothing_weights, o.smoothing_weights);
  o.window = text.window;
  o.latency_cap = text.latency_cap;
  o.neighbours = text.neighbours;
  o.lag_frames = text.lag_frames;
  o.within_state = text.within_state;
  o.trellis_weight = text.trellis_weight;
  o.causal_smoothing = text.causal_smoothing;
  return o;
}

ResponseOptions with_overrides(ResponseOptions o, const ResponseOverrides& v) {
  if (v.decoder) o.decoder.kind = *v.decoder;
  if (v.window) o.decoder.window = *v.window;
  if (v.window_start) o.decoder.window_start = *v.window_start;
  if (v.latency_cap) {
    if (*v.latency_cap >= 0) {
      o.decoder.latency_cap = *v.latency_cap;
    } else {
      o.decoder.latency_cap.reset();
    }
  }
  if (v.synthesis) o.synthesis = *v.synthesis;
  if (v.neighbours) o.neighbours.k = *v.neighbours;
  if (v.lag_frames) o.neighbours.lag_frames = *v.lag_frames;
  if (v.within_state) o.neighbours.within_state = *v.within_state;
  if (v.trellis) o.trellis.rule = *v.trellis;
  if (v.trellis_weight) o.trellis.smoothness_weight = *v.trellis_weight;
  if (v.smoothing_weights) o.smoothing.weights = *v.smoothing_weights;
  if (v.causal_smoothing) o.smoothing.causal = true;
  o.validate();
  return o;
}

ResponseOptions thesis_response_options() {
  ResponseOptions o;
  o.synthesis = SynthesisKind::Trellis;
  return o;
}

ResponseOptions recorded_response_options(const DualHmm& model) {
  const nlohmann::json& recorded = model.parts().response;
  if (recorded.is_null()) return thesis_response_options();
  return response_options_from_json(recorded, "the model's recorded response settings");
}

std::vector<Eigen::Index> nearest_rows(const Eigen::Ref<const Eigen::MatrixXd>& candidates,
                                       const Eigen::Ref<const Eigen::VectorXd>& query, int k,
                                       const std::vector<Eigen::Index>& subset) {
  if (candidates.cols() != query.size())
    throw DimensionError("nearest rows: query length", candidates.cols(), query.size());
  if (k < 1) throw InvalidArgument(fmt::format("nearest rows: k must be ≥ 1, got {}", k));
  std::vector<std::pair<double, Eigen::Index>> d;
  const Eigen::Index count =
      subset.empty() ? candidates.rows() : static_cast<Eigen::Index>(subset.size());
  d.reserve(static_cast<std::size_t>(count));
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index row = subset.empty() ? i : subset[static_cast<std::size_t>(i)];
    d.emplace_back((candidates.row(row).transpose() - query).squaredNorm(), row);
  }
  const std::size_t keep = std::min<std::size_t>(static_cast<std::size_t>(k), d.size());
  // (distance, row) pairs order ties by row, so the result does not depend on the sort.
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(keep), d.end());
  std::vector<Eigen::Index> out(keep);
  for (std::size_t i = 0; i < keep; ++i) out[i] = d[i].second;
  return out;
}

namespace {
// Room pose of a model-frame pose, given the model_from_room transform of its input frame.
Eigen::VectorXd to_room(const DualHmm& model, const Eigen::Ref<const Eigen::VectorXd>& pose,
                        const SceneTransform& model_from_room) {
  if (model.parts().frame == CoordinateFrame::Room) return pose;
  return transformed_pose(pose, model_from_room.inverse());
}
// One training frame's neighbour features: A's full pose (model frame), then the pose
// lag_frames earlier in its recording times lag_weight.
Eigen::MatrixXd training_features(const DualHmm& model, const NeighbourOptions& n) {
  const auto& a = model.parts().a_frames;
  if (n.lag_frames == 0) return a;
  Eigen::MatrixXd f(a.rows(), 2 * a.cols());
  for (Eigen::Index t = 0; t < a.rows(); ++t) {
    f.row(t).head(a.cols()) = a.row(t);
    f.row(t).tail(a.cols()) = n.lag_weight * a.row(model.earlier_frame(t, n.lag_frames));
  }
  return f;
}

Eigen::VectorXd mean_of_rows(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m.cols());
  for (const Eigen::Index r : rows) sum += m.row(r).transpose();
  return sum / static_cast<double>(rows.size());
}
}  // namespace

ResponseStream::ResponseStream(const DualHmm& model, const ResponseOptions& options)
    : model_(&model),
      options_((options.validate(), options)),
      decoder_(make_decoder(options.decoder, model.log_initial(), model.log_transition())),
      trellis_(model, options.trellis),
      smoother_(options.smoothing) {
  one_frame_.point_names = model.parts().point_names_a;
  one_frame_.fps = model.parts().fps;
  one_frame_.positions_mm.resize(0, 3 * static_cast<Eigen::Index>(one_frame_.point_names.size()));
  emission_row_.resize(1, model.states());
  if (options_.synthesis != SynthesisKind::Trellis)
    training_features_ = training_features(model, options_.neighbours);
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
      p.frame == CoordinateFrame::Body ? std::max(1, p.body_frame.heading_frames) : 1;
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
  if (options_.synthesis != SynthesisKind::Trellis) {
    const NeighbourOptions& n = options_.neighbours;
    recent_a_model_.push_back(in_model);
    while (static_cast<Eigen::Index>(recent_a_model_.size()) > n.lag_frames + 1)
      recent_a_model_.pop_front();
    if (n.lag_frames == 0) {
      features_.push_back(in_model);
    } else {
      Eigen::VectorXd f(2 * in_model.size());
      f << in_model, n.lag_weight * recent_a_model_.front();
      features_.push_back(std::move(f));
    }
  }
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
  if (options_.synthesis == SynthesisKind::Neighbours) {
    for (const auto& d : decided_) synthesise(d.frame, d.state, -1, out);
    return;
  }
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
  Eigen::VectorXd pose;
  if (options_.synthesis != SynthesisKind::Neighbours) {
    pose = options_.reconstruct_reduced
               ? p.eigenspace_b.reconstruct(p.b_reduced.row(item).transpose())
               : Eigen::VectorXd(p.b_frames.row(item).transpose());
  }
  if (options_.synthesis != SynthesisKind::Trellis) {
    const NeighbourOptions& n = options_.neighbours;
    static const std::vector<Eigen::Index> all;
    const auto& subset = n.within_state ? p.clusters[static_cast<std::size_t>(state)] : all;
    const std::vector<Eigen::Index> rows = nearest_rows(
        training_features_, features_[static_cast<std::size_t>(frame - base_)], n.k, subset);
    const Eigen::VectorXd mean = mean_of_rows(p.b_frames, rows);
    if (options_.synthesis == SynthesisKind::Blend) {
      pose = 0.5 * (pose + mean);
    } else {
      item = rows.front();
      pose = mean;
    }
  }
  states_.push_back(state);
  items_.push_back(item);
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
    if (!features_.empty()) features_.pop_front();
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

ResponseResult respond(const DualHmm& model, const MotionClip& a) {
  return respond(model, a, recorded_response_options(model));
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

// The baselines look up the recorded training frames only: a lookup table of the data as given,
// without the model's turned copies.
MotionClip nearest_neighbours_mean_baseline(const DualHmm& model, const MotionClip& a, int k) {
  if (k < 1) throw InvalidArgument(fmt::format("k-nearest baseline: k must be ≥ 1, got {}", k));
  const auto& p = model.parts();
  const Eigen::Index recorded = p.recorded_frames;
  return baseline(model, a, [&p, k, recorded](const Eigen::VectorXd& in_model) {
    return mean_of_rows(p.b_frames, nearest_rows(p.a_frames.topRows(recorded), in_model, k));
  });
}

MotionClip nearest_neighbour_baseline(const DualHmm& model, const MotionClip& a) {
  const auto& p = model.parts();
  const Eigen::Index recorded = p.recorded_frames;
  // In A's full pose space (model frame): the baseline must not get weaker or stronger with the
  // number of dimensions the model keeps.
  return baseline(model, a, [&p, recorded](const Eigen::VectorXd& in_model) {
    Eigen::Index best = 0;
    (p.a_frames.topRows(recorded).rowwise() - in_model.transpose())
        .rowwise()
        .squaredNorm()
        .minCoeff(&best);
    return Eigen::VectorXd(p.b_frames.row(best).transpose());
  });
}

}  // namespace duet
