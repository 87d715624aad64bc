// Decode + synthesise per frame at thesis size (60 states, 7 dims, 1600 training frames) for each
// decoder (target ≤ 50 µs/frame), beside a naive windowed Viterbi that recomputes every
// window from scratch with the textbook per-element loops.
#include <benchmark/benchmark.h>

#include <Eigen/QR>
#include <random>

#include "duet/decode/response.hpp"
#include "duet/model/hmm_kernels.hpp"

namespace {

using namespace duet;

constexpr int kStates = 60, kDims = 7, kPoints = 10, kTrainFrames = 1600, kInputFrames = 600;

DualHmm thesis_size_model() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.01, 1.0);
  auto random = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = z(rng);
    return m;
  };
  DualHmmParts p;
  for (int q = 0; q < kPoints; ++q) {
    p.point_names_a.push_back("p" + std::to_string(q));
    p.point_names_b.push_back("p" + std::to_string(q));
  }
  const Eigen::MatrixXd basis =
      Eigen::HouseholderQR<Eigen::MatrixXd>(random(3 * kPoints, kDims)).householderQ() *
      Eigen::MatrixXd::Identity(3 * kPoints, kDims);
  p.eigenspace_a = Eigenspace(Eigen::VectorXd::Zero(3 * kPoints), basis,
                              Eigen::VectorXd::LinSpaced(kDims, 10.0 * kDims, 10.0));
  p.eigenspace_b = p.eigenspace_a;
  p.initial = Eigen::VectorXd::Constant(kStates, 1.0 / kStates);
  p.transition.resize(kStates, kStates);
  for (int i = 0; i < kStates; ++i) {
    for (int j = 0; j < kStates; ++j) p.transition(i, j) = u(rng) + (i == j ? 20.0 : 0.0);
    p.transition.row(i) /= p.transition.row(i).sum();
  }
  const Eigen::MatrixXd means_a = 20.0 * random(kStates, kDims),
                        means_b = 20.0 * random(kStates, kDims);
  std::vector<Gaussian> ga, gb;
  for (int i = 0; i < kStates; ++i) {
    const Eigen::MatrixXd m = random(kDims, kDims);
    const Eigen::MatrixXd cov = m * m.transpose() + Eigen::MatrixXd::Identity(kDims, kDims);
    ga.emplace_back(means_a.row(i).transpose(), cov);
    gb.emplace_back(means_b.row(i).transpose(), cov);
  }
  p.emission_a = GaussianEmission(ga, CovarianceType::Full);
  p.emission_b = GaussianEmission(gb, CovarianceType::Full);
  p.a_reduced.resize(kTrainFrames, kDims);
  p.b_reduced.resize(kTrainFrames, kDims);
  p.clusters.assign(kStates, {});
  p.next_frame.resize(kTrainFrames);
  for (int t = 0; t < kTrainFrames; ++t) {
    const int s = (t / 27) % kStates;  // runs of ~27 frames per state, as 1600 / 60
    p.a_reduced.row(t) = means_a.row(s) + random(1, kDims);
    p.b_reduced.row(t) = means_b.row(s) + random(1, kDims);
    p.clusters[static_cast<std::size_t>(s)].push_back(t);
    p.next_frame(t) = std::min(t + 1, kTrainFrames - 1);
  }
  p.b_frames = p.eigenspace_b.reconstruct_frames(p.b_reduced);
  p.mean_b_pose = p.b_frames.colwise().mean().transpose();
  return DualHmm(std::move(p));
}

const DualHmm& model() {
  static const DualHmm m = thesis_size_model();
  return m;
}

Eigen::MatrixXd input_frames() {
  const auto& p = model().parts();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  Eigen::MatrixXd reduced(kInputFrames, kDims);
  for (int t = 0; t < kInputFrames; ++t) {
    reduced.row(t) = p.a_reduced.row((t * 3) % kTrainFrames);
    for (int d = 0; d < kDims; ++d) reduced(t, d) += 0.5 * z(rng);
  }
  return p.eigenspace_a.reconstruct_frames(reduced);
}

void run_response(benchmark::State& state, const ResponseOptions& options) {
  const Eigen::MatrixXd a = input_frames();
  for (auto _ : state) {
    ResponseStream stream(model(), options);
    std::size_t out = 0;
    for (Eigen::Index t = 0; t < a.rows(); ++t) out += stream.push(a.row(t).transpose()).size();
    out += stream.finish().size();
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * a.rows());
  state.counters["us_per_frame"] = benchmark::Counter(
      static_cast<double>(state.iterations() * a.rows()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::kIs1000);
}
void BM_Respond(benchmark::State& state, DecoderKind kind, TrellisRule rule) {
  ResponseOptions options = thesis_response_options();
  options.decoder.kind = kind;
  options.trellis.rule = rule;
  run_response(state, options);
}
// The neighbour mean (the default synthesis): k nearest of the 1600 training frames in A's full
// pose, then the mean of their B frames; `within` searches the decoded state's cluster only.
void BM_RespondNeighbours(benchmark::State& state, DecoderKind kind, bool within, int lag) {
  ResponseOptions options;
  options.decoder.kind = kind;
  options.neighbours.k = 20;
  options.neighbours.within_state = within;
  options.neighbours.lag_frames = lag;
  run_response(state, options);
}
BENCHMARK_CAPTURE(BM_RespondNeighbours, windowed_all, DecoderKind::Windowed, false, 0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RespondNeighbours, windowed_all_lag30, DecoderKind::Windowed, false, 30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RespondNeighbours, windowed_within_state, DecoderKind::Windowed, true, 0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Respond, standard_dp, DecoderKind::Standard, TrellisRule::ShortestPath)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Respond, windowed_dp, DecoderKind::Windowed, TrellisRule::ShortestPath)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Respond, online_dp, DecoderKind::Online, TrellisRule::ShortestPath)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Respond, online_thesis, DecoderKind::Online, TrellisRule::Thesis)
    ->Unit(benchmark::kMillisecond);

Eigen::MatrixXd input_log_b() {
  const Eigen::MatrixXd a = input_frames();
  const auto& p = model().parts();
  return p.emission_a.log_likelihoods(p.eigenspace_a.project_frames(a));
}

void BM_DecodeOnly(benchmark::State& state, DecoderKind kind) {
  const Eigen::MatrixXd log_b = input_log_b();
  DecoderOptions options;
  options.kind = kind;
  const Eigen::VectorXd log_pi = model().log_initial();
  const Eigen::MatrixXd log_a = model().log_transition();
  for (auto _ : state) benchmark::DoNotOptimize(decode_all(options, log_pi, log_a, log_b));
  state.SetItemsProcessed(state.iterations() * log_b.rows());
}
BENCHMARK_CAPTURE(BM_DecodeOnly, standard, DecoderKind::Standard)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DecodeOnly, windowed, DecoderKind::Windowed)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DecodeOnly, online, DecoderKind::Online)->Unit(benchmark::kMillisecond);

// Baseline: windowed Viterbi, every window from scratch with the textbook per-element Viterbi.
void BM_DecodeOnly_NaiveWindowed(benchmark::State& state) {
  const Eigen::MatrixXd log_b = input_log_b();
  const Eigen::Index n = kStates, window = 10;
  const Eigen::MatrixXd log_a = model().log_transition();
  for (auto _ : state) {
    int previous = (kStates - 1) / 2;
    for (Eigen::Index k = 1; k < log_b.rows(); ++k) {
      const Eigen::Index end = std::min<Eigen::Index>(k + window - 2, log_b.rows() - 1);
      Eigen::VectorXd pinned =
          Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
      pinned(previous) = 0.0;
      previous = textbook::viterbi(pinned, log_a, log_b.middleRows(k - 1, end - k + 2)).states(1);
    }
    benchmark::DoNotOptimize(previous);
  }
  state.SetItemsProcessed(state.iterations() * log_b.rows());
}
BENCHMARK(BM_DecodeOnly_NaiveWindowed)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
