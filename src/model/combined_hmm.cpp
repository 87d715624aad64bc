#include "duet/model/combined_hmm.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>

#include "duet/io/error.hpp"

namespace duet {

std::vector<FrameRange> parts_between(const std::vector<Eigen::Index>& splits,
                                      Eigen::Index frames) {
  std::vector<FrameRange> parts;
  Eigen::Index begin = 0;
  for (std::size_t i = 0; i < splits.size(); ++i) {
    const Eigen::Index s = splits[i];
    if (s <= begin || s >= frames) {
      throw InvalidArgument(fmt::format(
          "split {} (frame {}) must be greater than {} and less than the {} frames of the "
          "sequence (splits are increasing frame indices, each the first frame of a new part)",
          i + 1, s, begin, frames));
    }
    parts.push_back({begin, s});
    begin = s;
  }
  if (frames <= begin) throw InvalidArgument("a sequence with no frames cannot be split");
  parts.push_back({begin, frames});
  return parts;
}

double hmm_bic(const GaussianHmm& hmm, double log_likelihood, Eigen::Index frames) {
  const double n = static_cast<double>(hmm.states());
  const double d = static_cast<double>(hmm.dims());
  const double c =
      hmm.emission().covariance_type() == CovarianceType::Full ? d * (d + 1.0) / 2.0 : d;
  const double parameters = (n - 1.0) + n * (n - 1.0) + n * (d + c);
  return -2.0 * log_likelihood + parameters * std::log(static_cast<double>(frames));
}

CombinedHmm CombinedHmm::join(const std::vector<GaussianHmm>& parts, double epsilon) {
  if (parts.empty()) throw InvalidArgument("a combined HMM needs at least one part");
  if (!(epsilon > 0.0 && epsilon < 1.0)) {
    throw InvalidArgument(fmt::format("epsilon must be in (0, 1), got {}", epsilon));
  }
  const Eigen::Index dims = parts.front().dims();
  const CovarianceType type = parts.front().emission().covariance_type();
  Eigen::Index n = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (parts[k].dims() != dims || parts[k].emission().covariance_type() != type) {
      throw InvalidArgument(fmt::format(
          "part {} has {} dimensions and {} covariances, part 1 {} and {}: the parts must share "
          "one eigenspace and covariance type",
          k + 1, parts[k].dims(),
          parts[k].emission().covariance_type() == CovarianceType::Full ? "full" : "diagonal", dims,
          type == CovarianceType::Full ? "full" : "diagonal"));
    }
    n += parts[k].states();
  }
  CombinedHmm combined;
  Eigen::MatrixXd transition = Eigen::MatrixXd::Constant(n, n, epsilon);
  Eigen::VectorXd initial(n);
  std::vector<Gaussian> gaussians;
  Eigen::Index first = 0;
  const double part_weight = 1.0 / static_cast<double>(parts.size());
  for (const GaussianHmm& part : parts) {
    const Eigen::Index m = part.states();
    transition.block(first, first, m, m) = part.transition();
    initial.segment(first, m) = part_weight * part.initial();
    for (const Gaussian& g : part.emission().gaussians()) gaussians.push_back(g);
    combined.blocks_.emplace_back(first, m);
    first += m;
  }
  for (Eigen::Index i = 0; i < n; ++i) transition.row(i) /= transition.row(i).sum();
  initial = (initial.array() + epsilon) / (1.0 + static_cast<double>(n) * epsilon);
  combined.hmm_ = GaussianHmm(std::move(initial), std::move(transition),
                              GaussianEmission(std::move(gaussians), type));
  return combined;
}

namespace {

// Part k of every sequence, as separate sequences.
std::vector<Eigen::MatrixXd> part_sequences(const std::vector<Eigen::MatrixXd>& sequences,
                                            const std::vector<Eigen::Index>& splits,
                                            std::size_t k) {
  std::vector<Eigen::MatrixXd> out;
  for (const Eigen::MatrixXd& sequence : sequences) {
    const FrameRange range = parts_between(splits, sequence.rows())[k];
    out.emplace_back(sequence.middleRows(range.begin, range.size()));
  }
  return out;
}

GaussianHmm train_part(const std::vector<Eigen::MatrixXd>& sequences, int states,
                       const CombinedHmmOptions& options, CombinedPart& info) {
  GaussianHmmOptions part_options = options.part;
  part_options.states = states;
  BaumWelchReport report;
  GaussianHmm hmm = GaussianHmm::train(sequences, part_options, &report);
  info.log_likelihood = report.log_likelihood;
  return hmm;
}

}  // namespace

std::vector<std::string> CombinedHmmOptions::problems() const {
  std::vector<std::string> p;
  for (std::size_t k = 0; k < states_per_part.size(); ++k) {
    if (states_per_part[k] < 1)
      p.push_back(fmt::format("part {} must have ≥ 1 state, got {}", k + 1, states_per_part[k]));
  }
  if (states_per_part.empty() && (bic_min_states < 1 || bic_max_states < bic_min_states)) {
    p.push_back(fmt::format("BIC range must satisfy 1 ≤ min ≤ max, got [{}, {}]", bic_min_states,
                            bic_max_states));
  }
  if (!(epsilon > 0.0 && epsilon < 1.0)) {
    p.push_back(fmt::format("epsilon (the starting off-block transition) must be in (0, 1), got {}",
                            epsilon));
  }
  GaussianHmmOptions each_part = part;
  each_part.states = 1;  // the count is per part; the rest must be valid
  for (const std::string& problem : each_part.problems()) p.push_back("part: " + problem);
  for (const std::string& problem : joint.problems()) p.push_back("joint: " + problem);
  return p;
}

void CombinedHmmOptions::validate() const { throw_problems("combined HMM", problems()); }

CombinedHmm CombinedHmm::train(const std::vector<Eigen::MatrixXd>& sequences,
                               const std::vector<Eigen::Index>& splits,
                               const CombinedHmmOptions& options, CombinedHmmReport* report) {
  options.validate();
  if (sequences.empty()) throw InvalidArgument("combined HMM training needs at least one sequence");
  const std::size_t part_count = splits.size() + 1;
  if (!options.states_per_part.empty() && options.states_per_part.size() != part_count) {
    throw InvalidArgument(fmt::format("{} splits make {} parts, but {} state counts were given",
                                      splits.size(), part_count, options.states_per_part.size()));
  }
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    try {
      parts_between(splits, sequences[s].rows());
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(fmt::format("sequence {}: {}", s + 1, e.what()));
    }
  }

  CombinedHmmReport local;
  std::vector<GaussianHmm> hmms;
  for (std::size_t k = 0; k < part_count; ++k) {
    const std::vector<Eigen::MatrixXd> part = part_sequences(sequences, splits, k);
    CombinedPart info;
    for (const auto& p : part) info.frames += p.rows();
    if (!options.states_per_part.empty()) {
      hmms.push_back(train_part(part, options.states_per_part[k], options, info));
    } else {
      const int hi = static_cast<int>(std::min<Eigen::Index>(options.bic_max_states, info.frames));
      if (hi < options.bic_min_states) {
        throw NumericalError(
            fmt::format("part {} has {} frames, fewer than the smallest BIC candidate of {} states",
                        k + 1, info.frames, options.bic_min_states));
      }
      double best_bic = std::numeric_limits<double>::infinity();
      GaussianHmm best;
      std::vector<double> best_history;
      for (int states = options.bic_min_states; states <= hi; ++states) {
        GaussianHmm candidate = train_part(part, states, options, info);
        double log_likelihood = 0.0;
        for (const auto& p : part) log_likelihood += candidate.log_likelihood(p);
        const double bic = hmm_bic(candidate, log_likelihood, info.frames);
        info.bic.emplace_back(states, bic);
        if (bic < best_bic) {  // strict: ties keep fewer states
          best_bic = bic;
          best = std::move(candidate);
          best_history = info.log_likelihood;
        }
      }
      info.log_likelihood = best_history;
      hmms.push_back(std::move(best));
    }
    info.states = hmms.back().states();
    local.parts.push_back(std::move(info));
  }

  CombinedHmm combined = join(hmms, options.epsilon);
  for (std::size_t k = 0; k < part_count; ++k) {
    local.parts[k].first_state = combined.blocks_[k].first;
  }
  local.joint = combined.reestimate(sequences, options.joint);
  local.events = local.joint.events;
  if (report != nullptr) *report = std::move(local);
  return combined;
}

BaumWelchReport CombinedHmm::reestimate(const std::vector<Eigen::MatrixXd>& sequences,
                                        BaumWelchOptions options) {
  options.update_emissions = false;
  Eigen::VectorXd initial = hmm_.initial();
  Eigen::MatrixXd transition = hmm_.transition();
  GaussianEmission emission = hmm_.emission();
  BaumWelchReport report = baum_welch(sequences, initial, transition, emission, options);
  hmm_ = GaussianHmm(std::move(initial), std::move(transition), std::move(emission));
  return report;
}

double CombinedHmm::block_transition(std::size_t from, std::size_t to) const {
  const auto [fi, fn] = blocks_.at(from);
  const auto [ti, tn] = blocks_.at(to);
  return hmm_.transition().block(fi, ti, fn, tn).sum() / static_cast<double>(fn);
}

nlohmann::json CombinedHmm::blocks_json() const {
  nlohmann::json blocks = nlohmann::json::array();
  for (const auto& [first, states] : blocks_) blocks.push_back({first, states});
  return {{"blocks", blocks}};
}

MotionModel train_combined_motion_model(const std::vector<MotionClip>& clips,
                                        const std::vector<Eigen::Index>& splits,
                                        const MotionModelOptions& base,
                                        const CombinedHmmOptions& options,
                                        CombinedHmmReport* report) {
  options.validate();
  // One eigenspace on every clip's frames pooled, so all the parts' Gaussians live in it.
  FittedEigenspace fitted = fit_eigenspace(clips, base.frame, base.eigenspace);
  MotionModel model;
  model.points = std::move(fitted.points);
  model.fps = fitted.fps;
  model.frame = fitted.frame;
  model.eigenspace = std::move(fitted.eigenspace);
  const std::vector<Eigen::MatrixXd>& sequences = fitted.sequences;
  CombinedHmmReport local;
  const CombinedHmm combined = CombinedHmm::train(sequences, splits, options, &local);
  model.hmm = combined.hmm();
  nlohmann::json parts = nlohmann::json::array();
  for (const CombinedPart& part : local.parts) {
    parts.push_back({{"first_state", part.first_state},
                     {"states", part.states},
                     {"frames", part.frames},
                     {"bic", part.bic},
                     {"log_likelihood", part.log_likelihood}});
  }
  model.training = {{"combined",
                     {{"splits", splits},
                      {"epsilon", options.epsilon},
                      {"parts", parts},
                      {"joint_log_likelihood", local.joint.log_likelihood},
                      {"joint_iterations", local.joint.iterations},
                      {"joint_converged", local.joint.converged}}}};
  if (report != nullptr) *report = std::move(local);
  return model;
}

}  // namespace duet
