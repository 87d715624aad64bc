#include "duet/decode/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "duet/core/parallel.hpp"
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

namespace {
void check_same_points(const MotionClip& generated, const MotionClip& truth) {
  if (generated.point_names != truth.point_names) {
    throw InvalidArgument(
        fmt::format("evaluation: the true B has other points than the model's B ({} against {})",
                    truth.point_names.size(), generated.point_names.size()));
  }
}

// Mean over frames and points of the move of each point from one frame to the next.
double mean_jump_mm(const Eigen::MatrixXd& frames) {
  if (frames.rows() < 2) return 0.0;
  return per_frame_error_mm(frames.bottomRows(frames.rows() - 1), frames.topRows(frames.rows() - 1))
      .mean();
}
}  // namespace

ErrorSplit split_error(const MotionClip& generated, const MotionClip& truth, int max_lag) {
  check_same_points(generated, truth);
  const Eigen::MatrixXd& g = generated.positions_mm;
  const Eigen::MatrixXd& t = truth.positions_mm;
  if (g.rows() != t.rows()) throw DimensionError("error split: frames", t.rows(), g.rows());
  ErrorSplit split;
  const Eigen::Index frames = t.rows();
  if (frames == 0) return split;
  const auto axes = known_body_axes(truth.point_names);
  const Eigen::Index root = axes ? truth.index_of(axes->root) : 0;
  Eigen::MatrixXd g_centred = g, t_centred = t;
  for (Eigen::Index f = 0; f < frames; ++f) {
    split.placement_mm += (g.row(f).segment<3>(3 * root) - t.row(f).segment<3>(3 * root)).norm();
    for (Eigen::Index q = 0; q < g.cols() / 3; ++q) {
      g_centred.row(f).segment<3>(3 * q) -= g.row(f).segment<3>(3 * root);
      t_centred.row(f).segment<3>(3 * q) -= t.row(f).segment<3>(3 * root);
    }
  }
  split.placement_mm /= static_cast<double>(frames);
  split.pose_mm = per_frame_error_mm(g_centred, t_centred).mean();
  // Shifts that keep at least half the frames overlapping.
  const Eigen::Index reach = std::min<Eigen::Index>(max_lag, frames / 2);
  split.lagged_error_mm = std::numeric_limits<double>::infinity();
  for (Eigen::Index s = -reach; s <= reach; ++s) {
    const Eigen::Index n = frames - std::abs(s);
    // generated frame f against true frame f − s.
    const double e = s >= 0 ? per_frame_error_mm(g.bottomRows(n), t.topRows(n)).mean()
                            : per_frame_error_mm(g.topRows(n), t.bottomRows(n)).mean();
    if (e < split.lagged_error_mm - 1e-9 ||
        (std::abs(e - split.lagged_error_mm) <= 1e-9 && std::abs(s) < std::abs(split.lag_frames))) {
      split.lagged_error_mm = e;
      split.lag_frames = static_cast<int>(s);
    }
  }
  split.jump_mm = mean_jump_mm(g);
  split.truth_jump_mm = mean_jump_mm(t);
  return split;
}

ErrorCurve error_curve(const MotionClip& generated, const MotionClip& truth) {
  check_same_points(generated, truth);
  ErrorCurve curve;
  curve.per_frame_error_mm = per_frame_error_mm(generated.positions_mm, truth.positions_mm);
  curve.mean_error_mm = curve.per_frame_error_mm.size() > 0 ? curve.per_frame_error_mm.mean() : 0.0;
  curve.split = split_error(generated, truth);
  return curve;
}

ContactPoints contact_points(const DualHmm& model) {
  const auto& p = model.parts();
  const Eigen::Index frames = p.recorded_frames;
  if (frames < 1 || p.a_frames.rows() < frames)
    throw InvalidArgument("contact points: the model has no training frames");
  const Eigen::Index pa = p.a_frames.cols() / 3, pb = p.b_frames.cols() / 3;
  const auto rank = static_cast<std::size_t>(std::floor(0.1 * static_cast<double>(frames - 1)));
  ContactPoints best;
  best.training_distance_mm = std::numeric_limits<double>::infinity();
  std::vector<double> d(static_cast<std::size_t>(frames));
  for (Eigen::Index i = 0; i < pa; ++i)
    for (Eigen::Index j = 0; j < pb; ++j) {
      for (Eigen::Index t = 0; t < frames; ++t)
        d[static_cast<std::size_t>(t)] =
            (p.a_frames.row(t).segment<3>(3 * i) - p.b_frames.row(t).segment<3>(3 * j)).norm();
      std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(rank), d.end());
      if (d[rank] < best.training_distance_mm) {  // ties: the first pair in point order
        best.training_distance_mm = d[rank];
        best.a_point = p.point_names_a[static_cast<std::size_t>(i)];
        best.b_point = p.point_names_b[static_cast<std::size_t>(j)];
      }
    }
  return best;
}

Eigen::VectorXd contact_distance_mm(const MotionClip& a, const MotionClip& b,
                                    const ContactPoints& contact) {
  if (a.frames() != b.frames()) throw DimensionError("contact: B's frames", a.frames(), b.frames());
  auto column = [](const MotionClip& clip, const std::string& name, const char* who) {
    const auto it = std::find(clip.point_names.begin(), clip.point_names.end(), name);
    if (it == clip.point_names.end())
      throw InvalidArgument(fmt::format("contact: {} has no point '{}'", who, name));
    return 3 * static_cast<Eigen::Index>(it - clip.point_names.begin());
  };
  const Eigen::Index ca = column(a, contact.a_point, "A"), cb = column(b, contact.b_point, "B");
  Eigen::VectorXd out(a.frames());
  for (Eigen::Index t = 0; t < a.frames(); ++t)
    out(t) = (a.positions_mm.row(t).segment<3>(ca) - b.positions_mm.row(t).segment<3>(cb)).norm();
  return out;
}

int knn_baseline_k(const DualHmm& model) {
  const nlohmann::json& s = model.parts().selection;
  if (s.is_object() && s.contains("knn_baseline_k") && s.at("knn_baseline_k").is_number_integer())
    return std::max(1, s.at("knn_baseline_k").get<int>());
  return 10;
}

PairEvaluation evaluate_pair(const DualHmm& model, const NamedPair& test,
                             const std::vector<DecoderSetting>& settings) {
  PairEvaluation result;
  result.name = test.name;
  result.frames = test.pair.a.frames();
  result.contact = contact_points(model);
  result.truth_contact_mm = contact_distance_mm(test.pair.a, test.pair.b, result.contact);
  // One curve with its contact distance (the generated B against A's contact point).
  auto curve = [&](const MotionClip& generated) {
    ErrorCurve c = error_curve(generated, test.pair.b);
    c.contact_mm = contact_distance_mm(test.pair.a, generated, result.contact);
    return c;
  };
  const DecoderEvaluation* standard = nullptr;
  const DecoderEvaluation* online = nullptr;
  result.decoders.reserve(settings.size());
  for (const DecoderSetting& setting : settings) {
    ResponseResult generated = respond(model, test.pair.a, setting.options);
    result.decoders.push_back({setting.name, curve(generated.b), std::move(generated.states),
                               std::move(generated.latency_frames)});
    const DecoderOptions& d = setting.options.decoder;
    if (d.kind == DecoderKind::Standard) standard = &result.decoders.back();
    if (d.kind == DecoderKind::Online && !d.latency_cap) online = &result.decoders.back();
  }
  result.online_path_equals_offline =
      standard != nullptr && online != nullptr && standard->states == online->states;
  result.mean_pose_baseline = curve(mean_pose_baseline(model, test.pair.a));
  result.nearest_neighbour_baseline = curve(nearest_neighbour_baseline(model, test.pair.a));
  result.nearest_neighbours_mean_baseline =
      curve(nearest_neighbours_mean_baseline(model, test.pair.a, knn_baseline_k(model)));
  return result;
}

const std::vector<std::string>& baseline_names() {
  static const std::vector<std::string> names{"mean_pose", "nearest_neighbour", "knn_mean"};
  return names;
}

const ErrorCurve& curve_of(const PairEvaluation& pair, const std::string& name) {
  if (name == "mean_pose") return pair.mean_pose_baseline;
  if (name == "nearest_neighbour") return pair.nearest_neighbour_baseline;
  if (name == "knn_mean") return pair.nearest_neighbours_mean_baseline;
  for (const DecoderEvaluation& d : pair.decoders)
    if (d.name == name) return d.error;
  throw InvalidArgument(fmt::format("evaluation: no setting '{}' in '{}'", name, pair.name));
}

double pooled_mean_error_mm(const std::vector<PairEvaluation>& pairs, const std::string& name) {
  double sum = 0.0;
  Eigen::Index frames = 0;
  for (const PairEvaluation& pair : pairs) {
    const ErrorCurve& curve = curve_of(pair, name);
    sum += curve.per_frame_error_mm.sum();
    frames += curve.per_frame_error_mm.size();
  }
  return frames > 0 ? sum / static_cast<double>(frames) : 0.0;
}

ErrorSplit pooled_error_split(const std::vector<PairEvaluation>& pairs, const std::string& name) {
  ErrorSplit sum;
  double lag = 0.0, frames = 0.0;
  for (const PairEvaluation& pair : pairs) {
    const ErrorSplit& s = curve_of(pair, name).split;
    const double w = static_cast<double>(pair.frames);
    sum.placement_mm += w * s.placement_mm;
    sum.pose_mm += w * s.pose_mm;
    lag += w * s.lag_frames;
    sum.lagged_error_mm += w * s.lagged_error_mm;
    sum.jump_mm += w * s.jump_mm;
    sum.truth_jump_mm += w * s.truth_jump_mm;
    frames += w;
  }
  if (frames == 0.0) return sum;
  sum.placement_mm /= frames;
  sum.pose_mm /= frames;
  sum.lag_frames = static_cast<int>(std::lround(lag / frames));
  sum.lagged_error_mm /= frames;
  sum.jump_mm /= frames;
  sum.truth_jump_mm /= frames;
  return sum;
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

namespace {
nlohmann::json split_json(const ErrorSplit& s) {
  return {{"placement_mm", s.placement_mm}, {"pose_mm", s.pose_mm},
          {"lag_frames", s.lag_frames},     {"lagged_error_mm", s.lagged_error_mm},
          {"jump_mm", s.jump_mm},           {"truth_jump_mm", s.truth_jump_mm}};
}

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json curve_json(const ErrorCurve& curve) {
  return {{"mean_error_mm", curve.mean_error_mm},
          {"split", split_json(curve.split)},
          {"per_frame_error_mm", to_vector(curve.per_frame_error_mm)},
          {"contact_mm", to_vector(curve.contact_mm)}};
}

// The pooled contact distance of several per-frame curves: mean and share within 100 mm.
nlohmann::json pooled_contact_json(const std::vector<const Eigen::VectorXd*>& curves) {
  double sum = 0.0;
  Eigen::Index frames = 0, near = 0;
  for (const Eigen::VectorXd* c : curves) {
    sum += c->sum();
    frames += c->size();
    near += (c->array() <= 100.0).count();
  }
  const double n = static_cast<double>(std::max<Eigen::Index>(1, frames));
  return {{"mean_mm", sum / n}, {"within_100mm", static_cast<double>(near) / n}};
}
}  // namespace

nlohmann::json evaluation_json(const DualHmm& model, const std::vector<PairEvaluation>& results,
                               const ResponseOptions& response,
                               std::optional<std::size_t> training_pairs) {
  std::vector<std::string> names;
  if (!results.empty())
    for (const auto& d : results.front().decoders) names.push_back(d.name);
  names.insert(names.end(), baseline_names().begin(), baseline_names().end());
  bool all_paths_equal = true;
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& r : results) {
    nlohmann::json decoders = nlohmann::json::object();
    for (const auto& d : r.decoders) {
      nlohmann::json entry = curve_json(d.error);
      std::vector<Eigen::Index> lat = d.latency_frames;
      std::sort(lat.begin(), lat.end());
      entry["latency_frames"] = {{"median", lat.empty() ? 0 : lat[lat.size() / 2]},
                                 {"max", lat.empty() ? 0 : lat.back()}};
      decoders[d.name] = entry;
    }
    nlohmann::json baselines = nlohmann::json::object();
    for (const auto& b : baseline_names()) baselines[b] = curve_json(curve_of(r, b));
    all_paths_equal = all_paths_equal && r.online_path_equals_offline;
    pairs.push_back({{"name", r.name},
                     {"frames", r.frames},
                     {"decoders", decoders},
                     {"baselines", baselines},
                     {"truth_contact_mm", to_vector(r.truth_contact_mm)},
                     {"online_path_equals_offline", r.online_path_equals_offline}});
  }
  nlohmann::json contact = nlohmann::json::object();
  if (!results.empty()) {
    contact["a_point"] = results.front().contact.a_point;
    contact["b_point"] = results.front().contact.b_point;
    contact["training_distance_mm"] = results.front().contact.training_distance_mm;
    std::vector<const Eigen::VectorXd*> truth;
    for (const auto& r : results) truth.push_back(&r.truth_contact_mm);
    contact["truth"] = pooled_contact_json(truth);
    for (const auto& n : names) {
      std::vector<const Eigen::VectorXd*> curves;
      for (const auto& r : results) curves.push_back(&curve_of(r, n).contact_mm);
      contact[n] = pooled_contact_json(curves);
    }
  }
  nlohmann::json summary = nlohmann::json::object();
  nlohmann::json splits = nlohmann::json::object();
  for (const auto& n : names) {
    summary[n] = pooled_mean_error_mm(results, n);
    splits[n] = split_json(pooled_error_split(results, n));
  }
  return {{"model",
           {{"states", model.states()},
            {"dims_a", model.dims_a()},
            {"dims_b", model.dims_b()},
            {"frame", response_frame_name(model.parts().frame)},
            {"training_pairs",
             training_pairs ? nlohmann::json(*training_pairs) : nlohmann::json(nullptr)},
            {"knn_baseline_k", knn_baseline_k(model)}}},
          {"response", to_json(response)},
          {"test_pairs", pairs},
          {"selection", model.parts().selection},
          {"mean_error_mm", summary},
          {"error_split", splits},
          {"contact", contact},
          {"online_path_equals_offline", all_paths_equal}};
}

std::vector<std::string> ResponseChoiceOptions::problems() const {
  std::vector<std::string> p = base.problems();
  if (frames.empty()) p.emplace_back("frames must not be empty");
  if (heading_frames < 1)
    p.push_back(fmt::format("heading_frames must be ≥ 1, got {}", heading_frames));
  if (states.empty()) p.emplace_back("states must not be empty");
  for (const int n : states)
    if (n < 1) p.push_back(fmt::format("states must be ≥ 1, got {}", n));
  if (dims < 1) p.push_back(fmt::format("dims must be ≥ 1, got {}", dims));
  if (neighbour_counts.empty()) p.emplace_back("neighbour counts must not be empty");
  for (const int k : neighbour_counts)
    if (k < 1) p.push_back(fmt::format("neighbour counts must be ≥ 1, got {}", k));
  if (lag_seconds.empty()) p.emplace_back("lags must not be empty");
  for (const double l : lag_seconds)
    if (!(std::isfinite(l) && l >= 0.0))
      p.push_back(fmt::format("lags must be finite and ≥ 0, got {}", l));
  if (!try_trellis && synthesis && *synthesis != SynthesisKind::Neighbours)
    p.push_back(fmt::format("synthesis must be neighbours without the trellis, got {}",
                            to_string(*synthesis)));
  if (energy && !(*energy > 0.0 && *energy <= 1.0))
    p.push_back(fmt::format("energy must be in (0, 1], got {}", *energy));
  if (blocks < 2) p.push_back(fmt::format("blocks must be ≥ 2, got {}", blocks));
  if (capped_latency < 0)
    p.push_back(fmt::format("capped_latency must be ≥ 0, got {}", capped_latency));
  if (threads < 0) p.push_back(fmt::format("threads must be ≥ 0, got {}", threads));
  return p;
}

void ResponseChoiceOptions::validate() const { throw_problems("response choice", problems()); }

ResponseChoiceOptions to_choice_options(const ResponseChoiceRequest& r) {
  ResponseChoiceOptions o;
  o.base.hmm.baum_welch.max_iterations = r.iterations;
  o.base.hmm.baum_welch.tolerance = r.tolerance;
  o.base.hmm.baum_welch.transition_floor = r.transition_floor;
  o.base.hmm.baum_welch.seed = r.seed;
  o.base.pooled_eigenspace = !r.separate_eigenspaces;
  o.base.turned_copies = r.turned_copies;
  if (r.states) o.states = {*r.states};
  if (r.frame) o.frames = {*r.frame};
  if (r.heading_frames) o.heading_frames = *r.heading_frames;
  if (r.covariance) o.covariance = *r.covariance;
  if (r.dims) o.dims = *r.dims;
  if (r.energy) o.energy = *r.energy;
  o.synthesis = r.synthesis;
  if (r.neighbours) o.neighbour_counts = {*r.neighbours};
  if (r.lag_seconds) o.lag_seconds = {*r.lag_seconds};
  o.threads = r.threads;
  o.validate();
  return o;
}

namespace {

struct InnerFold {
  std::vector<TrainingPair> train;
  std::vector<TrainingPair> held_out;
};

// Leave one group out; with one group, every pair cut into `blocks` parts, each held out in turn
// (the parts left on either side train as separate recordings).
std::vector<InnerFold> inner_folds(const std::vector<NamedPair>& pairs,
                                   const std::vector<int>& groups, int blocks) {
  std::vector<int> distinct = groups;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<InnerFold> folds;
  if (distinct.size() >= 2) {
    for (const int group : distinct) {
      InnerFold fold;
      for (std::size_t i = 0; i < pairs.size(); ++i)
        (groups[i] == group ? fold.held_out : fold.train).push_back(pairs[i].pair);
      folds.push_back(std::move(fold));
    }
    return folds;
  }
  for (int b = 0; b < blocks; ++b) {
    InnerFold fold;
    for (const NamedPair& named : pairs) {
      const Eigen::Index n = named.pair.a.frames();
      const Eigen::Index from = n * b / blocks, to = n * (b + 1) / blocks;
      auto part = [&named](Eigen::Index first, Eigen::Index count) {
        return TrainingPair{slice_frames(named.pair.a, first, count),
                            slice_frames(named.pair.b, first, count)};
      };
      if (to - from >= 2) fold.held_out.push_back(part(from, to - from));
      if (from >= 2) fold.train.push_back(part(0, from));
      if (n - to >= 2) fold.train.push_back(part(to, n - to));
    }
    if (!fold.train.empty() && !fold.held_out.empty()) folds.push_back(std::move(fold));
  }
  return folds;
}

struct TrainingConfig {
  std::string name;
  DualHmmOptions options;
  bool first_of_frame = false;  // decoder-free candidates and baselines are scored here only
};

struct ResponseConfig {
  std::string name;
  ResponseOptions options;
  bool needs_states = true;  // false: the output does not depend on the decoded states
};

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::infinity();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

ResponseChoice choose_response_model(
    const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
    const ResponseChoiceOptions& options,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  options.validate();
  if (pairs.empty()) throw InvalidArgument("response choice: no training pairs");
  if (groups.size() != pairs.size())
    throw InvalidArgument(fmt::format("response choice: {} groups for {} training pairs",
                                      groups.size(), pairs.size()));
  const double fps = pairs.front().pair.a.fps;
  Eigen::Index frames = 0;
  for (const auto& p : pairs) frames += p.pair.a.frames();
  const std::vector<InnerFold> folds = inner_folds(pairs, groups, options.blocks);
  const bool by_group =
      std::any_of(groups.begin(), groups.end(), [&](int g) { return g != groups.front(); });
  if (folds.empty())
    throw InvalidArgument("response choice: the training pairs are too short to hold any part out");

  // Dimensions every fold can hold: fewer than its frames and the pose length.
  Eigen::Index smallest_fold = frames;
  for (const auto& f : folds) {
    Eigen::Index n = 0;
    for (const auto& p : f.train) n += p.a.frames();
    smallest_fold = std::min(smallest_fold, n);
  }
  const int dims = static_cast<int>(std::max<Eigen::Index>(
      1, std::min<Eigen::Index>({options.dims, pairs.front().pair.a.positions_mm.cols(),
                                 pairs.front().pair.b.positions_mm.cols(), smallest_fold - 1})));

  std::vector<TrainingConfig> configs;
  for (const CoordinateFrame frame : options.frames) {
    for (std::size_t s = 0; s < options.states.size(); ++s) {
      TrainingConfig c;
      c.options = options.base;
      c.options.frame = frame;
      c.options.body_frame.heading_frames =
          frame == CoordinateFrame::Body ? options.heading_frames : 1;
      c.options.hmm.states = options.states[s];
      c.options.hmm.covariance = options.covariance;
      if (options.energy) {
        c.options.eigenspace.dims.reset();
        c.options.eigenspace.energy = *options.energy;
      } else {
        c.options.eigenspace.dims = dims;
      }
      c.name = fmt::format("{}/s{}", response_frame_name(frame), options.states[s]);
      c.first_of_frame = s == 0;
      configs.push_back(std::move(c));
    }
  }
  std::vector<ResponseConfig> responses;
  for (const int k : options.neighbour_counts) {
    for (const double lag : options.lag_seconds) {
      for (const bool within : {false, true}) {
        if (within && !options.try_within_state) continue;
        ResponseConfig r;
        r.options.synthesis = SynthesisKind::Neighbours;
        r.options.neighbours.k = k;
        r.options.neighbours.lag_frames = static_cast<int>(std::lround(lag * fps));
        r.options.neighbours.within_state = within;
        r.needs_states = within;
        r.name = fmt::format("k{}{}{}", k, lag > 0.0 ? fmt::format("/lag{}s", lag) : "",
                             within ? "/state" : "");
        responses.push_back(std::move(r));
      }
    }
  }
  if (options.try_trellis) {
    responses.push_back({"trellis", thesis_response_options(), true});
    ResponseConfig rule{"trellis/thesis-rule", thesis_response_options(), true};
    rule.options.trellis.rule = TrellisRule::Thesis;
    responses.push_back(std::move(rule));
    {
      for (const int k : options.neighbour_counts) {
        ResponseConfig blend{fmt::format("blend/k{}", k), thesis_response_options(), true};
        blend.options.synthesis = SynthesisKind::Blend;
        blend.options.neighbours.k = k;
        responses.push_back(std::move(blend));
      }
    }
  }
  if (options.synthesis)
    std::erase_if(responses, [&](const ResponseConfig& r) {
      return r.options.synthesis != *options.synthesis;
    });
  const std::size_t baselines = options.neighbour_counts.size();

  // errors[config][fold][response or baseline][held-out recording]
  const std::size_t slots = responses.size() + baselines;
  std::vector<std::vector<std::vector<std::vector<double>>>> errors(
      configs.size(), std::vector<std::vector<std::vector<double>>>(
                          folds.size(), std::vector<std::vector<double>>(slots)));
  const std::size_t jobs = configs.size() * folds.size();
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  parallel_for(jobs, resolve_thread_count(options.threads), [&](std::size_t job, int) {
    const std::size_t c = job / folds.size(), f = job % folds.size();
    const TrainingConfig& config = configs[c];
    const InnerFold& fold = folds[f];
    DualHmm model;
    try {
      model = DualHmm::train(fold.train, config.options);
    } catch (const Error& e) {
      throw InvalidArgument(fmt::format("response choice, candidate {}, inner fold {} of {}: {}",
                                        config.name, f + 1, folds.size(), e.what()));
    }
    for (std::size_t r = 0; r < responses.size(); ++r) {
      if (!responses[r].needs_states && !config.first_of_frame) continue;
      const std::vector<DecoderSetting> settings =
          evaluation_settings(responses[r].options, options.capped_latency);
      const std::size_t used = responses[r].needs_states ? settings.size() : 1;
      for (const TrainingPair& test : fold.held_out) {
        double sum = 0.0;
        for (std::size_t d = 0; d < used; ++d)
          sum += per_frame_error_mm(respond(model, test.a, settings[d].options).b.positions_mm,
                                    test.b.positions_mm)
                     .mean();
        errors[c][f][r].push_back(sum / static_cast<double>(used));
      }
    }
    if (config.first_of_frame) {
      for (std::size_t k = 0; k < baselines; ++k)
        for (const TrainingPair& test : fold.held_out)
          errors[c][f][responses.size() + k].push_back(
              per_frame_error_mm(
                  nearest_neighbours_mean_baseline(model, test.a, options.neighbour_counts[k])
                      .positions_mm,
                  test.b.positions_mm)
                  .mean());
    }
    const std::size_t now = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(now, jobs + 1);
    }
  });

  auto score = [&](std::size_t c, std::size_t slot) {
    std::vector<double> all;
    for (std::size_t f = 0; f < folds.size(); ++f)
      all.insert(all.end(), errors[c][f][slot].begin(), errors[c][f][slot].end());
    return median(all);
  };
  ResponseChoice choice;
  choice.folds = static_cast<int>(folds.size());
  std::size_t best_c = 0, best_r = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < configs.size(); ++c) {
    for (std::size_t r = 0; r < responses.size(); ++r) {
      if (!responses[r].needs_states && !configs[c].first_of_frame) continue;
      const double e = score(c, r);
      choice.scores.push_back({configs[c].name + "/" + responses[r].name, e});
      if (e < best) {
        best = e;
        best_c = c;
        best_r = r;
      }
    }
  }
  // Baseline 3's k: the best frame-by-frame neighbour mean in the chosen frame.
  std::size_t frame_config = 0;
  for (std::size_t c = 0; c < configs.size(); ++c)
    if (configs[c].first_of_frame && configs[c].options.frame == configs[best_c].options.frame)
      frame_config = c;
  double best_k_error = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < baselines; ++k) {
    const double e = score(frame_config, responses.size() + k);
    if (e < best_k_error) {
      best_k_error = e;
      choice.knn_baseline_k = options.neighbour_counts[k];
    }
  }

  choice.chosen = configs[best_c].name + "/" + responses[best_r].name;
  choice.response = responses[best_r].options;
  std::vector<TrainingPair> all;
  for (const auto& p : pairs) all.push_back(p.pair);
  try {
    choice.model = DualHmm::train(all, configs[best_c].options, &choice.report);
  } catch (const Error& e) {
    throw InvalidArgument(
        fmt::format("response choice, chosen {}: {}", configs[best_c].name, e.what()));
  }
  nlohmann::json scores = nlohmann::json::array();
  for (const auto& s : choice.scores)
    scores.push_back({{"candidate", s.name}, {"inner_error_mm", s.inner_error_mm}});
  choice.model.record_choice(
      to_json(choice.response),
      {{"chosen", choice.chosen},
       {"criterion", "median over held-out recordings of the error (mm), averaged over decoders"},
       {"folds", choice.folds},
       {"inner_validation", by_group ? "leave one group out" : "held-out parts of each recording"},
       {"knn_baseline_k", choice.knn_baseline_k},
       {"dims", dims},
       {"candidates", scores}});
  if (progress) progress(jobs + 1, jobs + 1);
  return choice;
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
