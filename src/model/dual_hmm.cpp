#include "duet/model/dual_hmm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"

namespace duet {

CoordinateFrame parse_response_frame(const std::string& name) {
  if (name == "room") return CoordinateFrame::Room;
  if (name == "relative" || name == "body") return CoordinateFrame::Body;
  throw InvalidArgument(fmt::format("unknown frame '{}': expected room or relative", name));
}

std::string response_frame_name(CoordinateFrame frame) {
  return frame == CoordinateFrame::Room ? "room" : "relative";
}

TurnedCopies parse_turned_copies(const std::string& name) {
  if (name == "none") return TurnedCopies::None;
  if (name == "missing") return TurnedCopies::Missing;
  if (name == "all") return TurnedCopies::All;
  throw InvalidArgument(
      fmt::format("unknown turned copies '{}': expected none, missing or all", name));
}

std::string to_string(TurnedCopies copies) {
  switch (copies) {
    case TurnedCopies::None:
      return "none";
    case TurnedCopies::Missing:
      return "missing";
    case TurnedCopies::All:
      return "all";
  }
  return "missing";
}

namespace {
// Per frame, the ground position (x, z; y = 0) of the mean of the clip's points.
std::vector<Eigen::Vector3d> ground_track(const MotionClip& clip) {
  std::vector<Eigen::Vector3d> track;
  const Eigen::Index points = clip.points();
  for (Eigen::Index t = 0; t < clip.frames(); ++t) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (Eigen::Index q = 0; q < points; ++q)
      sum += clip.positions_mm.row(t).segment<3>(3 * q).transpose();
    Eigen::Vector3d mean = sum / static_cast<double>(std::max<Eigen::Index>(1, points));
    mean.y() = 0.0;
    track.push_back(mean);
  }
  return track;
}

// The mean ground position of every point of `clip` over its frames (the mean of its track).
Eigen::Vector3d mean_ground_position(const MotionClip& clip) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : ground_track(clip)) sum += p;
  return sum / static_cast<double>(std::max<Eigen::Index>(1, clip.frames()));
}
}  // namespace

TrainingPair turned_copy(const TrainingPair& pair) {
  const Eigen::Vector3d mid = 0.5 * (mean_ground_position(pair.a) + mean_ground_position(pair.b));
  // x' = R x + t with R a half turn about Y and t = 2·mid keeps the midpoint where it is.
  SceneTransform half_turn;
  half_turn.rotation = Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal();
  half_turn.translation_mm = 2.0 * mid;
  return TrainingPair{transformed(pair.a, half_turn), transformed(pair.b, half_turn)};
}

std::vector<TrainingPair> with_turned_copies(const std::vector<TrainingPair>& pairs,
                                             TurnedCopies which) {
  std::vector<TrainingPair> out = pairs;
  if (which == TurnedCopies::None) return out;
  std::vector<std::vector<Eigen::Vector3d>> a_tracks;
  for (const auto& pair : pairs) a_tracks.push_back(ground_track(pair.a));
  for (const auto& pair : pairs) {
    TrainingPair copy = turned_copy(pair);
    if (which == TurnedCopies::Missing) {
      // Covered: some recorded A, at some frame, stood within half this pair's A–B distance of
      // where the copy's A stands at some frame. Frames, not means: in a pull both people travel,
      // and a copy whose A walks where the recorded A walked would answer from the wrong side.
      const double reach =
          0.5 * (mean_ground_position(pair.a) - mean_ground_position(pair.b)).norm();
      bool covered = false;
      for (const Eigen::Vector3d& c : ground_track(copy.a)) {
        for (const auto& track : a_tracks) {
          covered = std::any_of(track.begin(), track.end(),
                                [&](const Eigen::Vector3d& p) { return (p - c).norm() <= reach; });
          if (covered) break;
        }
        if (covered) break;
      }
      if (covered) continue;
    }
    out.push_back(std::move(copy));
  }
  return out;
}

std::vector<std::string> DualHmmOptions::problems() const {
  std::vector<std::string> p = hmm.problems();
  for (std::string& problem : eigenspace.problems()) p.push_back(std::move(problem));
  if (body_frame.heading_frames < 1)
    p.push_back(
        fmt::format("body frame heading_frames must be ≥ 1, got {}", body_frame.heading_frames));
  return p;
}

void DualHmmOptions::validate() const { throw_problems("dual HMM", problems()); }

namespace {

void check_parts(const DualHmmParts& p) {
  const Eigen::Index n = p.initial.size();
  if (n == 0) throw InvalidArgument("dual HMM: no states");
  if (p.transition.rows() != n || p.transition.cols() != n)
    throw DimensionError("dual HMM: transition matrix size (= states)", n, p.transition.rows());
  if (p.emission_a.states() != n)
    throw DimensionError("dual HMM: A-Gaussians", n, p.emission_a.states());
  if (p.emission_b.states() != n)
    throw DimensionError("dual HMM: B-Gaussians", n, p.emission_b.states());
  if (p.emission_a.dims() != p.eigenspace_a.dims())
    throw DimensionError("dual HMM: A-Gaussian dimension (= A's eigenspace dims)",
                         p.eigenspace_a.dims(), p.emission_a.dims());
  if (p.emission_b.dims() != p.eigenspace_b.dims())
    throw DimensionError("dual HMM: B-Gaussian dimension (= B's eigenspace dims)",
                         p.eigenspace_b.dims(), p.emission_b.dims());
  const Eigen::Index da = 3 * static_cast<Eigen::Index>(p.point_names_a.size());
  const Eigen::Index db = 3 * static_cast<Eigen::Index>(p.point_names_b.size());
  if (p.eigenspace_a.input_dims() != da)
    throw DimensionError("dual HMM: A's eigenspace input (3 × A's points)", da,
                         p.eigenspace_a.input_dims());
  if (p.eigenspace_b.input_dims() != db)
    throw DimensionError("dual HMM: B's eigenspace input (3 × B's points)", db,
                         p.eigenspace_b.input_dims());
  const Eigen::Index frames = p.a_reduced.rows();
  if (frames == 0) throw InvalidArgument("dual HMM: no training frames");
  if (p.a_reduced.cols() != p.eigenspace_a.dims())
    throw DimensionError("dual HMM: reduced A frames' width", p.eigenspace_a.dims(),
                         p.a_reduced.cols());
  if (p.b_reduced.rows() != frames || p.b_reduced.cols() != p.eigenspace_b.dims())
    throw DimensionError("dual HMM: reduced B frames", frames, p.b_reduced.rows());
  if (p.b_frames.rows() != frames || p.b_frames.cols() != db)
    throw DimensionError("dual HMM: full B frames", frames, p.b_frames.rows());
  if (p.a_frames.rows() != frames || p.a_frames.cols() != p.eigenspace_a.input_dims())
    throw DimensionError("dual HMM: full A frames", frames, p.a_frames.rows());
  if (p.next_frame.size() != frames)
    throw DimensionError("dual HMM: next_frame", frames, p.next_frame.size());
  for (Eigen::Index t = 0; t < frames; ++t)
    if (p.next_frame(t) < 0 || p.next_frame(t) >= frames)
      throw InvalidArgument(
          fmt::format("dual HMM: next_frame({}) = {} is not a training frame", t, p.next_frame(t)));
  if (static_cast<Eigen::Index>(p.clusters.size()) != n)
    throw DimensionError("dual HMM: clusters (one per state)", n,
                         static_cast<Eigen::Index>(p.clusters.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& c = p.clusters[static_cast<std::size_t>(i)];
    if (c.empty()) throw InvalidArgument(fmt::format("dual HMM: state {} has an empty cluster", i));
    for (Eigen::Index f : c)
      if (f < 0 || f >= frames)
        throw InvalidArgument(
            fmt::format("dual HMM: cluster of state {} names frame {} of {}", i, f, frames));
  }
  if (p.mean_b_pose.size() != db)
    throw DimensionError("dual HMM: B's mean pose", db, p.mean_b_pose.size());
  if (p.recorded_frames < 0 || p.recorded_frames > frames)
    throw InvalidArgument(fmt::format("dual HMM: {} recorded frames of {} training frames",
                                      p.recorded_frames, frames));
  if (!(p.fps > 0.0)) throw InvalidArgument(fmt::format("dual HMM: fps {} is not positive", p.fps));
}

void check_pair_names(const std::vector<std::string>& expected, const std::vector<std::string>& got,
                      const std::string& what) {
  if (expected.size() != got.size())
    throw DimensionError(what + ": number of points", static_cast<std::int64_t>(expected.size()),
                         static_cast<std::int64_t>(got.size()));
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (expected[i] != got[i])
      throw InvalidArgument(fmt::format("{}: point {} is '{}' where the model has '{}'", what, i,
                                        got[i], expected[i]));
}

// Frames of a clip in the model's frame: Room keeps them, Relative puts each frame (of A, and
// the paired B frame) in A's body frame of that frame.
void to_model_frame(const TrainingPair& pair, const DualHmmOptions& options, Eigen::MatrixXd& a,
                    Eigen::MatrixXd& b) {
  a = pair.a.positions_mm;
  b = pair.b.positions_mm;
  if (options.frame == CoordinateFrame::Room) return;
  for (Eigen::Index t = 0; t < a.rows(); ++t) {
    const SceneTransform tr = body_from_room(pair.a, t, options.body_frame);
    a.row(t) = transformed_pose(pair.a.positions_mm.row(t).transpose(), tr).transpose();
    b.row(t) = transformed_pose(pair.b.positions_mm.row(t).transpose(), tr).transpose();
  }
}

const nlohmann::json& at(const nlohmann::json& j, const std::string& key, const std::string& where,
                         const std::string& source) {
  if (!j.is_object() || !j.contains(key))
    throw ParseError(source, {}, fmt::format("key '{}.{}' in the dual model", where, key));
  return j.at(key);
}

}  // namespace

DualHmm::DualHmm(DualHmmParts parts) : p_(std::move(parts)) {
  // A hand-set model or a file from before a_frames was stored: rebuild A's full frames.
  if (p_.a_frames.size() == 0 && p_.a_reduced.rows() > 0 &&
      p_.a_reduced.cols() == p_.eigenspace_a.dims()) {
    p_.a_frames = p_.eigenspace_a.reconstruct_frames(p_.a_reduced);
  }
  check_parts(p_);
  if (p_.recorded_frames == 0) p_.recorded_frames = p_.b_frames.rows();
  // A recording starts at frame 0 and after every frame that is its own successor (its last).
  recording_start_.resize(p_.next_frame.size());
  for (Eigen::Index t = 0; t < p_.next_frame.size(); ++t)
    recording_start_(t) =
        (t == 0 || p_.next_frame(t - 1) == t - 1) ? static_cast<int>(t) : recording_start_(t - 1);
}

void DualHmm::record_choice(nlohmann::json response, nlohmann::json selection) {
  p_.response = std::move(response);
  p_.selection = std::move(selection);
}

Eigen::Index DualHmm::earlier_frame(Eigen::Index t, Eigen::Index lag) const {
  return std::max<Eigen::Index>(recording_start_(t), t - lag);
}

Eigen::VectorXd DualHmm::log_initial() const { return p_.initial.array().log(); }
Eigen::MatrixXd DualHmm::log_transition() const { return p_.transition.array().log(); }

void DualHmm::check_input(const MotionClip& a) const {
  check_pair_names(p_.point_names_a, a.point_names, "input A");
  if (a.positions_mm.cols() != 3 * a.points())
    throw DimensionError("input A: columns (3 × points)", 3 * a.points(), a.positions_mm.cols());
  for (Eigen::Index t = 0; t < a.frames(); ++t)
    for (Eigen::Index c = 0; c < a.positions_mm.cols(); ++c)
      if (!std::isfinite(a.positions_mm(t, c)))
        throw NumericalError(fmt::format(
            "input A: frame {} point '{}' coordinate {} is not finite (fill gaps first)", t,
            p_.point_names_a[static_cast<std::size_t>(c / 3)], "xyz"[c % 3]));
}

Eigen::VectorXd DualHmm::a_in_model_frame(const MotionClip& a, Eigen::Index frame,
                                          SceneTransform* model_from_room) const {
  SceneTransform tr;
  if (p_.frame == CoordinateFrame::Body) tr = body_from_room(a, frame, p_.body_frame);
  if (model_from_room) *model_from_room = tr;
  if (p_.frame == CoordinateFrame::Room) return a.positions_mm.row(frame).transpose();
  return transformed_pose(a.positions_mm.row(frame).transpose(), tr);
}

DualHmm DualHmm::train(const std::vector<TrainingPair>& pairs, const DualHmmOptions& options,
                       DualHmmReport* report) {
  options.validate();
  if (pairs.empty()) throw InvalidArgument("dual HMM: no training pairs");
  DualHmmParts p;
  p.point_names_a = pairs.front().a.point_names;
  p.point_names_b = pairs.front().b.point_names;
  p.fps = pairs.front().a.fps;
  p.frame = options.frame;
  p.body_frame = options.body_frame;
  p.pooled_eigenspace = options.pooled_eigenspace;

  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& pair = pairs[k];
    const std::string what = fmt::format("training pair {}", k + 1);
    validate(pair.a, what + " A");
    validate(pair.b, what + " B");
    check_pair_names(p.point_names_a, pair.a.point_names, what + " A");
    check_pair_names(p.point_names_b, pair.b.point_names, what + " B");
    if (pair.a.frames() != pair.b.frames())
      throw InvalidArgument(fmt::format("{}: A has {} frames, B {}; a pair must be time-aligned",
                                        what, pair.a.frames(), pair.b.frames()));
    if (pair.a.fps != p.fps || pair.b.fps != p.fps)
      throw InvalidArgument(fmt::format("{}: frame rate {} / {} differs from the first pair's {}",
                                        what, pair.a.fps, pair.b.fps, p.fps));
    if (!pair.a.positions_mm.allFinite() || !pair.b.positions_mm.allFinite())
      throw NumericalError(what + ": has missing (NaN) coordinates; fill gaps first");
  }
  const std::vector<TrainingPair> training = options.frame == CoordinateFrame::Room
                                                 ? with_turned_copies(pairs, options.turned_copies)
                                                 : pairs;
  DualHmmReport local;
  DualHmmReport& rep = report ? *report : local;
  rep.turned_copies = static_cast<int>(training.size() - pairs.size());

  std::vector<Eigen::MatrixXd> a_frames, b_frames;
  Eigen::Index total = 0;
  for (std::size_t k = 0; k < training.size(); ++k) {
    Eigen::MatrixXd a, b;
    to_model_frame(training[k], options, a, b);
    total += a.rows();
    if (k + 1 == pairs.size()) p.recorded_frames = total;
    a_frames.push_back(std::move(a));
    b_frames.push_back(std::move(b));
  }
  auto stack = [total](const std::vector<Eigen::MatrixXd>& parts_) {
    Eigen::MatrixXd m(total, parts_.front().cols());
    Eigen::Index row = 0;
    for (const auto& x : parts_) {
      m.middleRows(row, x.rows()) = x;
      row += x.rows();
    }
    return m;
  };
  const Eigen::MatrixXd all_a = stack(a_frames), all_b = stack(b_frames);
  // The turned copies join the neighbour lookup only: the eigenspaces, λ and the clusters are
  // learnt from the recorded frames, so the trellis and the states are the thesis's model of the
  // pairs as given (a copy's frames in a state's cluster would be picked from the wrong side).
  const Eigen::Index recorded = p.recorded_frames;
  const Eigen::MatrixXd recorded_a = all_a.topRows(recorded), recorded_b = all_b.topRows(recorded);

  if (options.pooled_eigenspace) {
    if (all_a.cols() != all_b.cols())
      throw InvalidArgument(fmt::format(
          "dual HMM: a pooled eigenspace needs A and B with the same number of points ({} vs {}); "
          "use separate eigenspaces",
          all_a.cols() / 3, all_b.cols() / 3));
    Eigen::MatrixXd pooled(2 * recorded, all_a.cols());
    pooled << recorded_a, recorded_b;
    p.eigenspace_a = Eigenspace::fit(pooled, options.eigenspace);
    p.eigenspace_b = p.eigenspace_a;
  } else {
    p.eigenspace_a = Eigenspace::fit(recorded_a, options.eigenspace);
    p.eigenspace_b = Eigenspace::fit(recorded_b, options.eigenspace);
  }
  p.a_reduced = p.eigenspace_a.project_frames(all_a);
  p.b_reduced = p.eigenspace_b.project_frames(all_b);
  p.b_frames = all_b;
  p.a_frames = all_a;
  p.mean_b_pose = recorded_b.colwise().mean().transpose();

  std::vector<Eigen::MatrixXd> b_sequences;
  p.next_frame.resize(total);
  Eigen::Index row = 0;
  for (const auto& b : b_frames) {
    if (row < recorded) b_sequences.push_back(p.b_reduced.middleRows(row, b.rows()));
    for (Eigen::Index t = 0; t < b.rows(); ++t)
      p.next_frame(row + t) = row + std::min<Eigen::Index>(t + 1, b.rows() - 1);
    row += b.rows();
  }
  const GaussianHmm hmm_b = GaussianHmm::train(b_sequences, options.hmm, &rep.baum_welch);
  p.initial = hmm_b.initial();
  p.transition = hmm_b.transition();
  p.emission_b = hmm_b.emission();

  // γ of every training frame under λ_B (eqs. 6.2.3–6.2.4 weight A's frames by it).
  const Eigen::Index n = hmm_b.states();
  Eigen::MatrixXd gamma(recorded, n);
  row = 0;
  for (const auto& seq : b_sequences) {
    gamma.middleRows(row, seq.rows()) = hmm_b.posteriors(seq).gamma;
    row += seq.rows();
  }
  std::vector<Gaussian> a_states;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(gamma.col(i).sum() > 0.0))
      throw NumericalError(
          fmt::format("dual HMM: state {} has no weight in any training frame", i));
    a_states.push_back(Gaussian::fit(p.a_reduced.topRows(recorded), gamma.col(i),
                                     options.hmm.covariance, options.hmm.baum_welch.refit.floor));
  }
  p.emission_a = GaussianEmission(std::move(a_states), options.hmm.covariance);

  // Step 4–5 of the thesis's summary: each B frame to its least-Mahalanobis state under λ_B.
  p.clusters.assign(static_cast<std::size_t>(n), {});
  for (Eigen::Index t = 0; t < recorded; ++t) {
    Eigen::Index best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = p.emission_b.state(i).mahalanobis_squared(p.b_reduced.row(t).transpose());
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    p.clusters[static_cast<std::size_t>(best)].push_back(t);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    auto& c = p.clusters[static_cast<std::size_t>(i)];
    if (!c.empty()) continue;
    Eigen::Index frame = 0;
    gamma.col(i).maxCoeff(&frame);
    c.push_back(frame);
    rep.warnings.push_back(fmt::format(
        "state {} is nearest (Mahalanobis) to no training frame; its cluster holds its most "
        "probable frame {}",
        i, frame));
  }
  return DualHmm(std::move(p));
}

nlohmann::json DualHmm::to_json() const {
  nlohmann::json clusters = nlohmann::json::array();
  for (const auto& c : p_.clusters) clusters.push_back(c);
  std::vector<Eigen::Index> next(p_.next_frame.data(), p_.next_frame.data() + p_.next_frame.size());
  nlohmann::json j = {
      {"type", "dual_hmm"},
      {"point_names_a", p_.point_names_a},
      {"point_names_b", p_.point_names_b},
      {"fps", p_.fps},
      {"frame", response_frame_name(p_.frame)},
      {"body_frame",
       {{"root", p_.body_frame.root},
        {"left", p_.body_frame.left},
        {"right", p_.body_frame.right},
        {"heading_frames", p_.body_frame.heading_frames}}},
      {"pooled_eigenspace", p_.pooled_eigenspace},
      {"eigenspace_a", p_.eigenspace_a.to_json()},
      {"initial", vector_to_json(p_.initial)},
      {"transition", matrix_to_json(p_.transition)},
      {"emission_a", p_.emission_a.to_json()},
      {"emission_b", p_.emission_b.to_json()},
      {"a_reduced", matrix_to_json(p_.a_reduced)},
      {"b_reduced", matrix_to_json(p_.b_reduced)},
      {"b_frames", matrix_to_json(p_.b_frames)},
      {"a_frames", matrix_to_json(p_.a_frames)},
      {"next_frame", next},
      {"clusters", clusters},
      {"mean_b_pose", vector_to_json(p_.mean_b_pose)},
  };
  if (!p_.pooled_eigenspace) j["eigenspace_b"] = p_.eigenspace_b.to_json();
  // Written only where turned copies were added, so files without them stay as they were.
  if (p_.recorded_frames < p_.b_frames.rows()) j["recorded_frames"] = p_.recorded_frames;
  if (!p_.response.is_null()) j["response"] = p_.response;
  if (!p_.selection.is_null()) j["selection"] = p_.selection;
  return j;
}

DualHmm DualHmm::from_json(const nlohmann::json& j, const std::string& source) {
  const std::string w = "dual";
  try {
    DualHmmParts p;
    p.point_names_a = at(j, "point_names_a", w, source).get<std::vector<std::string>>();
    p.point_names_b = at(j, "point_names_b", w, source).get<std::vector<std::string>>();
    p.fps = at(j, "fps", w, source).get<double>();
    p.frame = parse_response_frame(at(j, "frame", w, source).get<std::string>());
    const auto& bf = at(j, "body_frame", w, source);
    p.body_frame = {bf.at("root").get<std::string>(), bf.at("left").get<std::string>(),
                    bf.at("right").get<std::string>(),
                    // Files written before the option have the per-frame heading.
                    bf.contains("heading_frames") ? bf.at("heading_frames").get<int>() : 1};
    if (p.body_frame.heading_frames < 1)
      throw ParseError(source, {}, "'dual.body_frame.heading_frames' ≥ 1");
    p.pooled_eigenspace = at(j, "pooled_eigenspace", w, source).get<bool>();
    p.eigenspace_a = Eigenspace::from_json(at(j, "eigenspace_a", w, source), source);
    p.eigenspace_b = p.pooled_eigenspace
                         ? p.eigenspace_a
                         : Eigenspace::from_json(at(j, "eigenspace_b", w, source), source);
    p.initial = vector_from_json(at(j, "initial", w, source), "dual.initial", source);
    p.transition = matrix_from_json(at(j, "transition", w, source), "dual.transition", source);
    p.emission_a =
        GaussianEmission::from_json(at(j, "emission_a", w, source), "dual.emission_a", source);
    p.emission_b =
        GaussianEmission::from_json(at(j, "emission_b", w, source), "dual.emission_b", source);
    p.a_reduced = matrix_from_json(at(j, "a_reduced", w, source), "dual.a_reduced", source);
    p.b_reduced = matrix_from_json(at(j, "b_reduced", w, source), "dual.b_reduced", source);
    p.b_frames = matrix_from_json(at(j, "b_frames", w, source), "dual.b_frames", source);
    // Files written before a_frames was stored: rebuilt from a_reduced by the constructor.
    if (j.contains("a_frames"))
      p.a_frames = matrix_from_json(j.at("a_frames"), "dual.a_frames", source);
    const auto next = at(j, "next_frame", w, source).get<std::vector<Eigen::Index>>();
    p.next_frame = Eigen::Map<const Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1>>(
                       next.data(), static_cast<Eigen::Index>(next.size()))
                       .cast<int>();
    p.clusters = at(j, "clusters", w, source).get<std::vector<std::vector<Eigen::Index>>>();
    p.mean_b_pose = vector_from_json(at(j, "mean_b_pose", w, source), "dual.mean_b_pose", source);
    if (j.contains("recorded_frames")) {
      p.recorded_frames = j.at("recorded_frames").get<Eigen::Index>();
      if (p.recorded_frames < 1) throw ParseError(source, {}, "'dual.recorded_frames' ≥ 1");
    }
    // Files written before the training choice was recorded have neither.
    if (j.contains("response")) p.response = j.at("response");
    if (j.contains("selection")) p.selection = j.at("selection");
    return DualHmm(std::move(p));
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(source, {}, fmt::format("a well-formed dual model ({})", e.what()));
  } catch (const DimensionError& e) {
    throw ParseError(source, {}, fmt::format("a consistent dual model ({})", e.what()));
  } catch (const InvalidArgument& e) {
    throw ParseError(source, {}, fmt::format("a consistent dual model ({})", e.what()));
  }
}

void DualHmm::save(const std::string& path) const { write_model_file(path, "dual", to_json()); }

DualHmm DualHmm::load(const std::string& path) {
  const ModelFileContents contents = read_model_file(path);
  if (contents.kind != "dual")
    throw ParseError(path, FileLocation{1, std::nullopt},
                     fmt::format("a model of kind 'dual' (this one is '{}')", contents.kind));
  return from_json(contents.body, path);
}

}  // namespace duet
