#include "duet/model/gaussian_hmm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "duet/core/parallel.hpp"
#include "duet/io/error.hpp"
#include "duet/model/gaussian_mixture.hpp"
#include "duet/model/log_space.hpp"
#include "duet/model/model_file.hpp"
#include "forward_backward_batch.hpp"

namespace duet {
namespace {

// Probability given to a re-seeded state from every state (and in π), so that it can win
// frames back in the next E-step instead of staying unreachable.
constexpr double kReseedInflow = 1e-3;

// All frames of all sequences stacked in order; checks widths and finiteness.
struct StackedFrames {
  Eigen::MatrixXd frames;
  std::vector<Eigen::Index> offsets;  // offsets[k] = first row of sequence k; last = total
};

StackedFrames stack_sequences(const std::vector<Eigen::MatrixXd>& sequences, Eigen::Index dims) {
  if (sequences.empty()) throw InvalidArgument("HMM training needs at least one sequence");
  StackedFrames s;
  s.offsets.push_back(0);
  for (std::size_t k = 0; k < sequences.size(); ++k) {
    const Eigen::MatrixXd& seq = sequences[k];
    if (seq.cols() != dims) {
      throw DimensionError(fmt::format("dimensions of training sequence {}", k), dims, seq.cols());
    }
    if (seq.rows() == 0) throw InvalidArgument(fmt::format("training sequence {} is empty", k));
    if (!seq.allFinite()) {
      for (Eigen::Index t = 0; t < seq.rows(); ++t) {
        if (!seq.row(t).allFinite()) {
          throw NumericalError(
              fmt::format("training sequence {} frame {} has a non-finite value", k, t));
        }
      }
    }
    s.offsets.push_back(s.offsets.back() + seq.rows());
  }
  s.frames.resize(s.offsets.back(), dims);
  for (std::size_t k = 0; k < sequences.size(); ++k) {
    s.frames.middleRows(s.offsets[k], sequences[k].rows()) = sequences[k];
  }
  return s;
}

void check_stochastic(const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition,
                      Eigen::Index n) {
  if (initial.size() != n) throw DimensionError("HMM initial distribution size", n, initial.size());
  if (transition.rows() != n || transition.cols() != n) {
    throw DimensionError("HMM transition matrix size", n, transition.rows());
  }
  // 1e-6: a model file prints probabilities to round-trip, so only real errors exceed it.
  std::vector<std::string> p;
  if (!initial.allFinite() || initial.minCoeff() < 0.0 || std::abs(initial.sum() - 1.0) > 1e-6) {
    p.push_back("initial probabilities are not a probability vector");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!transition.row(i).allFinite() || transition.row(i).minCoeff() < 0.0 ||
        std::abs(transition.row(i).sum() - 1.0) > 1e-6) {
      p.push_back(fmt::format("transition row {} is not a probability vector", i));
    }
  }
  throw_problems("invalid HMM parameters", p);
}

void floor_rows(Eigen::MatrixXd& transition, double floor) {
  if (floor <= 0.0) return;
  transition = transition.cwiseMax(floor);
  transition.array().colwise() /= transition.rowwise().sum().array();
}

// Rows of `frames` nearest (Euclidean) to row `centre`, the centre first: the frames a lost
// state is re-seeded from.
Eigen::MatrixXd neighbourhood(const Eigen::MatrixXd& frames, Eigen::Index centre,
                              Eigen::Index count) {
  const Eigen::VectorXd distance = (frames.rowwise() - frames.row(centre)).rowwise().squaredNorm();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(frames.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  // Only the nearest `count` are needed; ties go to the earlier frame (as a stable sort would).
  std::partial_sort(order.begin(), order.begin() + count, order.end(),
                    [&](Eigen::Index a, Eigen::Index b) {
                      return distance(a) < distance(b) || (distance(a) == distance(b) && a < b);
                    });
  Eigen::MatrixXd out(count, frames.cols());
  for (Eigen::Index r = 0; r < count; ++r)
    out.row(r) = frames.row(order[static_cast<std::size_t>(r)]);
  return out;
}

}  // namespace

std::vector<std::string> BaumWelchOptions::problems() const {
  std::vector<std::string> p;
  if (max_iterations < 0)
    p.push_back(fmt::format("max_iterations must be ≥ 0, got {}", max_iterations));
  if (!(tolerance >= 0.0)) p.push_back(fmt::format("tolerance must be ≥ 0, got {}", tolerance));
  if (threads < 0) p.push_back(fmt::format("threads must be ≥ 0, got {}", threads));
  if (!(transition_floor >= 0.0 && transition_floor < 1.0))
    p.push_back(fmt::format("transition_floor must be in [0, 1), got {}", transition_floor));
  // The refit runs on `threads` (baum_welch sets it), so its own count is not checked.
  EmissionRefitOptions used = refit;
  used.threads = 0;
  for (std::string& problem : used.problems()) p.push_back(std::move(problem));
  return p;
}

void BaumWelchOptions::validate() const {
  throw_problems("invalid Baum-Welch options", problems());
}

std::vector<std::string> GaussianHmmOptions::problems() const {
  std::vector<std::string> p;
  if (states < 1) p.push_back(fmt::format("states must be ≥ 1, got {}", states));
  if (initialisation_iterations < 1) {
    p.push_back(
        fmt::format("initialisation_iterations must be ≥ 1, got {}", initialisation_iterations));
  }
  for (std::string& problem : baum_welch.problems()) p.push_back(std::move(problem));
  return p;
}

void GaussianHmmOptions::validate() const {
  throw_problems("invalid HMM training options", problems());
}

BaumWelchReport baum_welch(const std::vector<Eigen::MatrixXd>& sequences, Eigen::VectorXd& initial,
                           Eigen::MatrixXd& transition, Emission& emission,
                           const BaumWelchOptions& options) {
  options.validate();
  const Eigen::Index n = emission.states();
  check_stochastic(initial, transition, n);
  const StackedFrames stacked = stack_sequences(sequences, emission.dims());
  const std::size_t K = sequences.size();
  const Eigen::Index total = stacked.frames.rows();
  const int threads = resolve_thread_count(options.threads);

  // Sequences in groups that a worker runs through forward–backward in lock step, so that one
  // read of A serves the whole group: up to kGroup sequences a group, the group count rounded
  // up to a multiple of the thread count (at most K) to keep the workers evenly loaded. Every
  // sequence gets the same bits in any group (forward_backward_batch.hpp), so the grouping, and
  // with it the thread count, never changes the model.
  constexpr std::size_t kGroup = 4;
  const std::size_t threads_z = static_cast<std::size_t>(threads);
  const std::size_t wanted = (K + kGroup - 1) / kGroup;
  const std::vector<IndexRange> groups =
      split_into_chunks(K, (wanted + threads_z - 1) / threads_z * threads_z);
  std::size_t widest = 0;
  for (const IndexRange& g : groups) widest = std::max(widest, g.size());

  // Per sequence only what is small (log-likelihoods, Σξ); γ goes straight into `gamma`.
  std::vector<ForwardBackwardResult> results(K);
  std::vector<std::vector<ForwardBackwardWorkspace>> workspaces(threads_z);
  // Log-emission buffers a worker, as long as the longest sequence, so no iteration allocates.
  Eigen::Index longest = 0;
  for (const Eigen::MatrixXd& seq : sequences) longest = std::max(longest, seq.rows());
  std::vector<std::vector<Eigen::MatrixXd>> log_b(
      threads_z, std::vector<Eigen::MatrixXd>(widest, Eigen::MatrixXd(longest, n)));
  std::vector<std::vector<detail::ForwardBackwardTask>> tasks(threads_z);
  Eigen::MatrixXd gamma(total, n);
  EmissionRefitOptions refit = options.refit;
  refit.threads = threads;

  BaumWelchReport report;
  bool reseeded_last = false;
  for (int iteration = 0;; ++iteration) {
    // E-step, one job per group; each job writes only its sequences' results and rows of γ.
    const Eigen::VectorXd log_pi = initial.array().log();
    const Eigen::MatrixXd log_A = transition.array().log();
    parallel_for(groups.size(), threads, [&](std::size_t g, int worker) {
      const std::size_t w = static_cast<std::size_t>(worker);
      std::vector<detail::ForwardBackwardTask>& group = tasks[w];
      group.clear();
      for (std::size_t k = groups[g].begin; k < groups[g].end; ++k) {
        const Eigen::Index T = sequences[k].rows();
        Eigen::MatrixXd& buffer = log_b[w][k - groups[g].begin];
        auto lb = buffer.topRows(T);
        emission.log_likelihoods(sequences[k], lb);
        group.push_back({{buffer.data(), T, n, Eigen::OuterStride<>(buffer.outerStride())},
                         {gamma.data() + stacked.offsets[k], T, n, Eigen::OuterStride<>(total)},
                         &results[k]});
      }
      detail::forward_backward_batch(log_pi, log_A, options.update_transitions, group,
                                     workspaces[w]);
    });
    double log_likelihood = 0.0;
    for (const ForwardBackwardResult& r : results) log_likelihood += r.log_likelihood;
    report.log_likelihood.push_back(log_likelihood);
    if (options.progress) options.progress({iteration, options.max_iterations, log_likelihood});
    if (iteration > 0 && !reseeded_last) {
      const double gain = log_likelihood - report.log_likelihood[report.log_likelihood.size() - 2];
      if (gain < options.tolerance * static_cast<double>(total)) {
        report.converged = true;
        break;
      }
    }
    if (iteration == options.max_iterations) break;

    // M-step; sums over sequences in sequence order, so threads never change the result.
    if (options.update_initial) {
      Eigen::VectorXd first = Eigen::VectorXd::Zero(n);
      for (std::size_t k = 0; k < K; ++k) first += gamma.row(stacked.offsets[k]).transpose();
      initial = first / first.sum();
    }
    if (options.update_transitions) {
      Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(n, n);
      for (const ForwardBackwardResult& r : results) counts += r.transition_counts;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double row = counts.row(i).sum();
        // A state never left (or never visited before the last frame) keeps its row.
        if (row > 0.0) transition.row(i) = counts.row(i) / row;
      }
      floor_rows(transition, options.transition_floor);
    }
    reseeded_last = false;
    if (options.update_emissions) {
      const std::vector<Eigen::Index> lost = emission.refit(stacked.frames, gamma, refit);
      if (!lost.empty()) {
        // Worst-explained frames: lowest log P(o_t | o_<t) under the model just evaluated.
        Eigen::VectorXd fit(total);
        for (std::size_t k = 0; k < K; ++k) {
          fit.segment(stacked.offsets[k], sequences[k].rows()) = results[k].step_log_likelihood;
        }
        std::vector<Eigen::Index> order(static_cast<std::size_t>(total));
        std::iota(order.begin(), order.end(), Eigen::Index{0});
        // Only the first lost.size() are used; ties go to the earlier frame, as a stable sort.
        const std::size_t needed = std::min(order.size(), lost.size());
        std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(needed),
                          order.end(), [&](Eigen::Index a, Eigen::Index b) {
                            return fit(a) < fit(b) || (fit(a) == fit(b) && a < b);
                          });
        const Eigen::Index neighbours =
            std::min<Eigen::Index>(total, std::max<Eigen::Index>(10, 2 * emission.dims()));
        for (std::size_t l = 0; l < lost.size(); ++l) {
          const Eigen::Index state = lost[l];
          const Eigen::Index frame = order[l % order.size()];
          emission.reseed(state, neighbourhood(stacked.frames, frame, neighbours), refit);
          transition.col(state).array() += kReseedInflow;
          transition.row(state).setConstant(1.0);
          transition.array().colwise() /= transition.rowwise().sum().array();
          initial(state) += kReseedInflow;
          initial /= initial.sum();
          const double occupancy = gamma.col(state).sum();
          report.reseeds.push_back({iteration + 1, state, occupancy, frame});
          report.events.push_back(fmt::format(
              "iteration {}: state {} lost its frames (occupancy {:.3g}); re-seeded from frame {}",
              iteration + 1, state, occupancy, frame));
        }
        reseeded_last = true;
      }
    }
    report.iterations = iteration + 1;
  }
  return report;
}

GaussianHmm::GaussianHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition,
                         GaussianEmission emission)
    : initial_(std::move(initial)),
      transition_(std::move(transition)),
      emission_(std::move(emission)) {
  check_stochastic(initial_, transition_, emission_.states());
}

GaussianHmm GaussianHmm::train(const std::vector<Eigen::MatrixXd>& sequences,
                               const GaussianHmmOptions& options, BaumWelchReport* report) {
  options.validate();
  if (sequences.empty()) throw InvalidArgument("HMM training needs at least one sequence");
  const StackedFrames stacked = stack_sequences(sequences, sequences.front().cols());
  const Eigen::Index n = options.states;
  const Eigen::Index total = stacked.frames.rows();
  if (total < n) {
    throw NumericalError(fmt::format(
        "cannot train an HMM of {} states on {} frames: need at least one frame per state", n,
        total));
  }
  const CovarianceFloor& floor = options.baum_welch.refit.floor;

  // Initial states and a hard label per frame (for the initial π and A).
  std::vector<Gaussian> gaussians;
  std::vector<int> labels;
  if (options.initialisation == HmmInitialisation::Mixture) {
    MixtureOptions mixture_options;
    mixture_options.components = options.states;
    mixture_options.covariance = options.covariance;
    mixture_options.floor = floor;
    mixture_options.max_iterations = options.initialisation_iterations;
    mixture_options.seed = options.baum_welch.seed;
    const MixtureFit fit = fit_gaussian_mixture(stacked.frames, mixture_options);
    gaussians = fit.mixture.components;
    const Eigen::MatrixXd responsibilities = fit.mixture.log_responsibilities(stacked.frames);
    labels.resize(static_cast<std::size_t>(total));
    for (Eigen::Index t = 0; t < total; ++t) {
      Eigen::Index best = 0;
      responsibilities.row(t).maxCoeff(&best);
      labels[static_cast<std::size_t>(t)] = static_cast<int>(best);
    }
  } else {
    std::mt19937_64 rng(options.baum_welch.seed);
    const std::vector<int> seeds = kmeans_plus_plus_centres(stacked.frames, options.states, rng);
    Eigen::MatrixXd centres(n, stacked.frames.cols());
    for (Eigen::Index j = 0; j < n; ++j)
      centres.row(j) = stacked.frames.row(seeds[static_cast<std::size_t>(j)]);
    labels = kmeans(stacked.frames, centres, options.initialisation_iterations);
    // A cluster of fewer than two frames borrows the pooled covariance (its own is singular).
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(total);
    const Gaussian pooled = Gaussian::fit(stacked.frames, ones, options.covariance, floor);
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::VectorXd weights(total);
      for (Eigen::Index t = 0; t < total; ++t)
        weights(t) = labels[static_cast<std::size_t>(t)] == j ? 1.0 : 0.0;
      if (weights.sum() >= 2.0) {
        gaussians.push_back(Gaussian::fit(stacked.frames, weights, options.covariance, floor));
      } else {
        gaussians.emplace_back(centres.row(j).transpose(), pooled.covariance());
      }
    }
  }

  // Label counts with a pseudo-count of 1/n per entry (one per row), so no transition starts
  // at zero — Baum–Welch can never revive a zero.
  const double prior = 1.0 / static_cast<double>(n);
  Eigen::MatrixXd transition = Eigen::MatrixXd::Constant(n, n, prior);
  Eigen::VectorXd initial = Eigen::VectorXd::Constant(n, prior);
  for (std::size_t k = 0; k < sequences.size(); ++k) {
    const Eigen::Index begin = stacked.offsets[k];
    initial(labels[static_cast<std::size_t>(begin)]) += 1.0;
    for (Eigen::Index t = begin + 1; t < stacked.offsets[k + 1]; ++t) {
      transition(labels[static_cast<std::size_t>(t - 1)], labels[static_cast<std::size_t>(t)]) +=
          1.0;
    }
  }
  initial /= initial.sum();
  transition.array().colwise() /= transition.rowwise().sum().array();

  GaussianHmm model(std::move(initial), std::move(transition),
                    GaussianEmission(std::move(gaussians), options.covariance));
  BaumWelchReport trained = model.refine(sequences, options.baum_welch);
  if (report != nullptr) *report = std::move(trained);
  return model;
}

BaumWelchReport GaussianHmm::refine(const std::vector<Eigen::MatrixXd>& sequences,
                                    const BaumWelchOptions& options) {
  return baum_welch(sequences, initial_, transition_, emission_, options);
}

Eigen::VectorXd GaussianHmm::log_initial() const { return initial_.array().log(); }
Eigen::MatrixXd GaussianHmm::log_transition() const { return transition_.array().log(); }

double GaussianHmm::log_likelihood(const Eigen::Ref<const Eigen::MatrixXd>& sequence) const {
  return duet::log_likelihood(log_initial(), log_transition(), emission_.log_likelihoods(sequence));
}

ForwardBackwardResult GaussianHmm::posteriors(
    const Eigen::Ref<const Eigen::MatrixXd>& sequence) const {
  return forward_backward(log_initial(), log_transition(), emission_.log_likelihoods(sequence));
}

ViterbiPath GaussianHmm::viterbi(const Eigen::Ref<const Eigen::MatrixXd>& sequence) const {
  return duet::viterbi(log_initial(), log_transition(), emission_.log_likelihoods(sequence));
}

namespace {
Eigen::Index draw(const Eigen::Ref<const Eigen::VectorXd>& probabilities, std::mt19937_64& rng) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 * probabilities.sum();
  double cumulative = 0.0;
  for (Eigen::Index i = 0; i < probabilities.size(); ++i) {
    cumulative += probabilities(i);
    if (u < cumulative) return i;
  }
  return probabilities.size() - 1;
}
}  // namespace

HmmSample GaussianHmm::sample(Eigen::Index frames, std::mt19937_64& rng) const {
  HmmSample s;
  s.frames.resize(frames, dims());
  s.states.resize(frames);
  Eigen::Index state = 0;
  for (Eigen::Index t = 0; t < frames; ++t) {
    state = t == 0 ? draw(initial_, rng) : draw(transition_.row(state).transpose(), rng);
    s.states(t) = static_cast<int>(state);
    s.frames.row(t) = emission_.sample(state, rng).transpose();
  }
  return s;
}

nlohmann::json GaussianHmm::to_json() const {
  nlohmann::json j = emission_.to_json();
  j["type"] = "gaussian_hmm";
  j["states"] = states();
  j["dims"] = dims();
  j["initial"] = vector_to_json(initial_);
  j["transition"] = matrix_to_json(transition_);
  return j;
}

GaussianHmm GaussianHmm::from_json(const nlohmann::json& j, const std::string& source) {
  auto fail = [&](const std::string& expected) -> ParseError {
    return ParseError(source, FileLocation{}, expected);
  };
  // Compared as JSON: json::value("type", std::string()) throws a library exception where "type"
  // is there but not a string.
  if (!j.is_object() || !j.contains("type") || j["type"] != "gaussian_hmm") {
    throw fail("an object with \"type\": \"gaussian_hmm\"");
  }
  for (const char* key : {"initial", "transition"}) {
    if (!j.contains(key)) throw fail(fmt::format("key hmm.{}", key));
  }
  // The emission's keys sit at the top level of an HMM file.
  GaussianEmission emission = GaussianEmission::from_json(j, "hmm", source);
  Eigen::VectorXd initial = vector_from_json(j["initial"], "hmm.initial", source);
  Eigen::MatrixXd transition = matrix_from_json(j["transition"], "hmm.transition", source);
  const Eigen::Index n = initial.size();
  if (n == 0 || transition.rows() != n || transition.cols() != n || emission.states() != n) {
    throw fail(
        fmt::format("hmm.transition {0}×{0}, hmm.means {0} rows and {0} hmm.covariances "
                    "for {0} states",
                    n));
  }
  try {
    return GaussianHmm(std::move(initial), std::move(transition), std::move(emission));
  } catch (const Error& e) {
    throw fail(std::string("consistent HMM parameters (") + e.what() + ")");
  }
}

}  // namespace duet
