#include "duet/decode/trellis.hpp"

#include <fmt/format.h>

#include "duet/io/error.hpp"

namespace duet {

TrellisRule parse_trellis_rule(const std::string& name) {
  if (name == "thesis") return TrellisRule::Thesis;
  if (name == "dp") return TrellisRule::ShortestPath;
  throw InvalidArgument(fmt::format("unknown trellis rule '{}': expected thesis or dp", name));
}

std::string to_string(TrellisRule rule) { return rule == TrellisRule::Thesis ? "thesis" : "dp"; }

std::vector<std::string> TrellisOptions::problems() const {
  std::vector<std::string> p;
  if (!(smoothness_weight >= 0.0))
    p.push_back(fmt::format("smoothness weight must be ≥ 0, got {}", smoothness_weight));
  return p;
}

void TrellisOptions::validate() const { throw_problems("trellis", problems()); }

namespace {
Eigen::MatrixXd rows_of(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t k = 0; k < rows.size(); ++k)
    out.row(static_cast<Eigen::Index>(k)) = m.row(rows[k]);
  return out;
}
}  // namespace

CausalTrellis::CausalTrellis(const DualHmm& model, TrellisOptions options)
    : model_(&model), options_(options) {
  options_.validate();
  const auto& p = model.parts();
  columns_.resize(static_cast<std::size_t>(model.states()));
  for (Eigen::Index s = 0; s < model.states(); ++s) {
    Column& c = columns_[static_cast<std::size_t>(s)];
    c.items = p.clusters[static_cast<std::size_t>(s)];
    const auto& la = p.emission_a.state(s).cholesky_lower();
    const auto& lb = p.emission_b.state(s).cholesky_lower();
    c.a_white = la.triangularView<Eigen::Lower>().solve(rows_of(p.a_reduced, c.items).transpose());
    c.b_white = lb.triangularView<Eigen::Lower>().solve(rows_of(p.b_reduced, c.items).transpose());
    c.b_white_norm2 = c.b_white.colwise().squaredNorm().transpose();
  }
}

void CausalTrellis::input_costs(int state, const Eigen::Ref<const Eigen::VectorXd>& a_reduced,
                                Eigen::VectorXd& out) const {
  const Column& c = columns_[static_cast<std::size_t>(state)];
  if (a_reduced.size() != c.a_white.rows())
    throw DimensionError("trellis: input's reduced dimension", c.a_white.rows(), a_reduced.size());
  const Eigen::VectorXd v =
      model_->parts().emission_a.state(state).cholesky_lower().triangularView<Eigen::Lower>().solve(
          a_reduced);
  out = (c.a_white.colwise() - v).colwise().squaredNorm().transpose();
}

void CausalTrellis::smoothness_costs(const std::vector<Eigen::Index>& previous, int state,
                                     Eigen::MatrixXd& out) const {
  const auto& p = model_->parts();
  const Column& c = columns_[static_cast<std::size_t>(state)];
  Eigen::MatrixXd prev(p.b_reduced.cols(), static_cast<Eigen::Index>(previous.size()));
  for (std::size_t i = 0; i < previous.size(); ++i)
    prev.col(static_cast<Eigen::Index>(i)) = p.b_reduced.row(previous[i]).transpose();
  p.emission_b.state(state).cholesky_lower().triangularView<Eigen::Lower>().solveInPlace(prev);
  const Eigen::VectorXd prev_norm2 = prev.colwise().squaredNorm().transpose();
  // |u − v|² = |u|² + |v|² − 2 u·v, clamped: rounding must not make a distance negative.
  out.noalias() = -2.0 * prev.transpose() * c.b_white;
  out.colwise() += prev_norm2;
  out.rowwise() += c.b_white_norm2.transpose();
  out = out.cwiseMax(0.0);
}

Eigen::Index CausalTrellis::push(int state, const Eigen::Ref<const Eigen::VectorXd>& a_reduced) {
  const Column& c = columns_[static_cast<std::size_t>(state)];
  input_costs(state, a_reduced, scratch_a_);
  Eigen::VectorXd cost = scratch_a_;
  if (previous_state_) {
    if (options_.rule == TrellisRule::Thesis) {
      smoothness_costs(columns_[static_cast<std::size_t>(*previous_state_)].items, state,
                       scratch_d_);
      cost = scratch_d_.colwise().sum().transpose().cwiseProduct(scratch_a_);
    } else {
      const Eigen::Index prev = options_.follow_training_order
                                    ? model_->parts().next_frame(previous_item_)
                                    : previous_item_;
      smoothness_costs({prev}, state, scratch_d_);
      cost += options_.smoothness_weight * scratch_d_.row(0).transpose();
    }
  }
  Eigen::Index best = 0;
  cost.minCoeff(&best);
  previous_state_ = state;
  previous_item_ = c.items[static_cast<std::size_t>(best)];
  return previous_item_;
}

std::vector<Eigen::Index> CausalTrellis::solve(const Eigen::Ref<const Eigen::VectorXi>& states,
                                               const Eigen::Ref<const Eigen::MatrixXd>& a_reduced) {
  const Eigen::Index frames = states.size();
  if (a_reduced.rows() != frames)
    throw DimensionError("trellis: input frames (= decoded states)", frames, a_reduced.rows());
  std::vector<Eigen::Index> out(static_cast<std::size_t>(frames));
  if (options_.rule == TrellisRule::Thesis) {
    for (Eigen::Index t = 0; t < frames; ++t)
      out[static_cast<std::size_t>(t)] = push(states(t), a_reduced.row(t).transpose());
    return out;
  }
  if (frames == 0) return out;
  std::vector<Eigen::VectorXi> back(static_cast<std::size_t>(frames));
  Eigen::VectorXd cost;
  input_costs(states(0), a_reduced.row(0).transpose(), cost);
  for (Eigen::Index t = 1; t < frames; ++t) {
    const auto& prev_items = columns_[static_cast<std::size_t>(states(t - 1))].items;
    std::vector<Eigen::Index> prev = prev_items;
    if (options_.follow_training_order)
      for (auto& f : prev) f = model_->parts().next_frame(f);
    smoothness_costs(prev, states(t), scratch_d_);
    input_costs(states(t), a_reduced.row(t).transpose(), scratch_a_);
    const Eigen::Index p = scratch_d_.cols();
    Eigen::VectorXd next(p);
    Eigen::VectorXi& bp = back[static_cast<std::size_t>(t)];
    bp.resize(p);
    for (Eigen::Index j = 0; j < p; ++j) {
      Eigen::Index i = 0;
      next(j) =
          (cost + options_.smoothness_weight * scratch_d_.col(j)).minCoeff(&i) + scratch_a_(j);
      bp(j) = static_cast<int>(i);
    }
    cost.swap(next);
  }
  Eigen::Index j = 0;
  cost.minCoeff(&j);
  for (Eigen::Index t = frames - 1; t >= 0; --t) {
    out[static_cast<std::size_t>(t)] =
        columns_[static_cast<std::size_t>(states(t))].items[static_cast<std::size_t>(j)];
    if (t > 0) j = back[static_cast<std::size_t>(t)](j);
  }
  previous_state_ = states(frames - 1);
  previous_item_ = out.back();
  return out;
}

}  // namespace duet
