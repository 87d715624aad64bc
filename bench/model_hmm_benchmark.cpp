// Baum–Welch per iteration and Viterbi at three sizes (docs/model.md §Speed), each beside a
// straightforward textbook baseline (per-element log-space loops) measured in the same run:
//   thesis:      1600 frames in 7 sequences, 7 dims, 60 states, full covariance
//   corpus:      100 sequences × 1000 frames, 7 dims, 60 states, full (1 and 2 threads)
//   many states: 10 sequences × 1000 frames, 7 dims, 200 states, diagonal
// Rates are frames per second ("frames/s"); "ms/iter" is one Baum–Welch iteration;
// BM_BaumWelchPeakMemory's "peak MiB" is how far one baum_welch call raises the resident set.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/hmm_kernels.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace duet;

struct Size {
  int sequences;
  int frames_per_sequence;  // the first sequences get one more frame when frames don't divide
  int total_frames;
  int dims;
  int states;
  CovarianceType covariance;
};
constexpr Size kSizes[] = {
    {7, 0, 1600, 7, 60, CovarianceType::Full},
    {100, 1000, 100000, 7, 60, CovarianceType::Full},
    {10, 1000, 10000, 7, 200, CovarianceType::Diagonal},
};

struct Problem {
  GaussianHmm model;
  std::vector<MatrixXd> sequences;
};

// A model whose states sit at random points (spread 3) with random SPD covariances and a
// dominant diagonal in A (like a trained motion model), and data sampled from it.
const Problem& problem(int index) {
  static std::vector<std::unique_ptr<Problem>> cache(std::size(kSizes));
  auto& slot = cache[static_cast<std::size_t>(index)];
  if (slot) return *slot;
  const Size& s = kSizes[index];
  std::mt19937_64 rng(42 + static_cast<std::uint64_t>(index));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Gaussian> states;
  for (int j = 0; j < s.states; ++j) {
    VectorXd mean(s.dims);
    for (int k = 0; k < s.dims; ++k) mean(k) = 3.0 * normal(rng);
    MatrixXd root(s.dims, s.dims);
    for (int r = 0; r < s.dims; ++r)
      for (int c = 0; c < s.dims; ++c) root(r, c) = 0.3 * normal(rng);
    MatrixXd cov = root * root.transpose() + MatrixXd::Identity(s.dims, s.dims) * 0.2;
    if (s.covariance == CovarianceType::Diagonal) cov = MatrixXd(cov.diagonal().asDiagonal());
    states.emplace_back(mean, cov);
  }
  MatrixXd A(s.states, s.states);
  for (int i = 0; i < s.states; ++i)
    for (int j = 0; j < s.states; ++j) A(i, j) = uniform(rng) + (i == j ? 3.0 * s.states : 0.0);
  A.array().colwise() /= A.rowwise().sum().array();
  slot = std::make_unique<Problem>(Problem{GaussianHmm(VectorXd::Constant(s.states, 1.0 / s.states),
                                                       A, GaussianEmission(states, s.covariance)),
                                           {}});
  for (int k = 0; k < s.sequences; ++k) {
    const int frames = s.frames_per_sequence > 0
                           ? s.frames_per_sequence
                           : s.total_frames / s.sequences + (k < s.total_frames % s.sequences);
    slot->sequences.push_back(slot->model.sample(frames, rng).frames);
  }
  return *slot;
}

// A "kB" field of /proc/self/status, in MiB.
std::optional<double> status_mib(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024.0;
  }
  return std::nullopt;
}

// One Baum–Welch iteration (an E-step and an M-step) timed exactly: baum_welch with
// max_iterations = 1 + kIterations does kIterations more E- and M-steps than with
// max_iterations = 1 (both end with the same convergence-check E-step), so the difference of the
// two, divided by kIterations, is one iteration. Reported as the benchmark's (manual, wall-clock)
// time, with "cpu ms/iter" the same difference in process CPU time (the figure to quote on a
// loaded machine for one thread).
constexpr int kIterations = 4;

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_BaumWelch(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  BaumWelchOptions options;
  options.tolerance = 0.0;
  options.threads = static_cast<int>(state.range(1));
  double wall = 0.0;
  double cpu = 0.0;
  for (auto _ : state) {
    double iteration_wall = 0.0;
    for (const int iterations : {1, 1 + kIterations}) {
      options.max_iterations = iterations;
      Eigen::VectorXd initial = p.model.initial();
      Eigen::MatrixXd transition = p.model.transition();
      GaussianEmission emission = p.model.emission();
      const double sign = iterations == 1 ? -1.0 : 1.0;
      const double cpu_start = process_cpu_seconds();
      const auto start = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(baum_welch(p.sequences, initial, transition, emission, options));
      iteration_wall +=
          sign * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      cpu += sign * (process_cpu_seconds() - cpu_start);
    }
    state.SetIterationTime(std::max(0.0, iteration_wall) / kIterations);
    wall += iteration_wall;
  }
  const double frames = kSizes[state.range(0)].total_frames;
  const double iterations = kIterations * static_cast<double>(state.iterations());
  state.counters["frames/s"] = frames * iterations / wall;
  state.counters["ms/iter"] = 1e3 * wall / iterations;
  state.counters["cpu ms/iter"] = 1e3 * cpu / iterations;
}

// The memory one baum_welch call (one iteration) holds at its peak: "peak MiB" is the rise of the
// resident set (VmHWM after /proc/self/clear_refs, Linux) over what the process held before, in
// a forked child so that nothing here changes the timed benchmarks. The child first hands every
// free heap page back to the OS (malloc_trim) and fixes glibc's mmap threshold at 64 KiB, so
// that memory the call reuses from earlier benchmarks is counted when touched and each buffer of
// 64 KiB or more comes fresh from the OS and goes back when freed. "gamma MiB" is one copy of
// the posteriors γ, frames × states doubles, for scale.
void BM_BaumWelchPeakMemory(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  const Size& s = kSizes[state.range(0)];
  for (auto _ : state) {
    int channel[2];
    if (pipe(channel) != 0) {
      state.SkipWithError("pipe failed");
      return;
    }
    const pid_t child = fork();
    if (child == 0) {
      close(channel[0]);
      double peak = -1.0;
      const bool fixed = mallopt(M_MMAP_THRESHOLD, 64 << 10) == 1;
      malloc_trim(0);
      std::ofstream clear("/proc/self/clear_refs");
      clear << "5";
      clear.flush();
      const std::optional<double> resident = status_mib("VmRSS");
      if (fixed && clear.good() && resident) {
        BaumWelchOptions options;
        options.max_iterations = 1;
        options.threads = static_cast<int>(state.range(1));
        Eigen::VectorXd initial = p.model.initial();
        Eigen::MatrixXd transition = p.model.transition();
        GaussianEmission emission = p.model.emission();
        baum_welch(p.sequences, initial, transition, emission, options);
        if (const std::optional<double> high = status_mib("VmHWM")) peak = *high - *resident;
      }
      const bool sent = write(channel[1], &peak, sizeof peak) == sizeof peak;
      _exit(sent ? 0 : 1);
    }
    close(channel[1]);
    double peak = -1.0;
    const bool received = child > 0 && read(channel[0], &peak, sizeof peak) == sizeof peak;
    close(channel[0]);
    int status = 0;
    if (child > 0) waitpid(child, &status, 0);
    if (!received || peak < 0.0) {
      state.SkipWithError("peak resident memory not measurable here (needs Linux and glibc)");
      return;
    }
    state.counters["peak MiB"] = peak;
  }
  state.counters["gamma MiB"] =
      static_cast<double>(s.total_frames) * s.states * sizeof(double) / (1 << 20);
}

// Baseline: the same iteration with textbook log-space forward–backward (per-element log_add
// and ξ summed element by element), the same emissions and M-step; on the first
// `state.range(1)` sequences only, since it is slow; rates are per frame.
void BM_BaumWelchTextbook(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  const std::size_t sequences = std::min<std::size_t>(p.sequences.size(), state.range(1));
  double frames = 0;
  for (std::size_t k = 0; k < sequences; ++k) frames += static_cast<double>(p.sequences[k].rows());
  const Eigen::Index n = p.model.states();
  double seconds = 0.0;
  double cpu = 0.0;
  for (auto _ : state) {
    GaussianEmission emission = p.model.emission();
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    const VectorXd log_pi = p.model.log_initial();
    const MatrixXd log_A = p.model.log_transition();
    MatrixXd counts = MatrixXd::Zero(n, n);
    VectorXd first = VectorXd::Zero(n);
    MatrixXd all_frames(static_cast<Eigen::Index>(frames), p.model.dims());
    MatrixXd gamma(static_cast<Eigen::Index>(frames), n);
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < sequences; ++k) {
      const ForwardBackwardResult r =
          textbook::forward_backward(log_pi, log_A, emission.log_likelihoods(p.sequences[k]));
      counts += r.transition_counts;
      first += r.gamma.row(0).transpose();
      all_frames.middleRows(row, r.gamma.rows()) = p.sequences[k];
      gamma.middleRows(row, r.gamma.rows()) = r.gamma;
      row += r.gamma.rows();
    }
    MatrixXd transition = counts.array().colwise() / counts.rowwise().sum().array();
    benchmark::DoNotOptimize(transition);
    benchmark::DoNotOptimize(emission.refit(all_frames, gamma, EmissionRefitOptions{}));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cpu += process_cpu_seconds() - cpu_start;
  }
  state.counters["frames/s"] = frames * static_cast<double>(state.iterations()) / seconds;
  state.counters["ms/iter (these frames)"] =
      1e3 * seconds / static_cast<double>(state.iterations());
  state.counters["cpu ms/iter (these frames)"] =
      1e3 * cpu / static_cast<double>(state.iterations());
}

template <ViterbiPath (*Decode)(const Eigen::Ref<const VectorXd>&,
                                const Eigen::Ref<const MatrixXd>&,
                                const Eigen::Ref<const MatrixXd>&)>
void BM_ViterbiKernel(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  const std::size_t sequences = std::min<std::size_t>(p.sequences.size(), state.range(1));
  const VectorXd log_pi = p.model.log_initial();
  const MatrixXd log_A = p.model.log_transition();
  std::vector<MatrixXd> log_b;  // per sequence, T × n under the model
  double frames = 0;
  for (std::size_t k = 0; k < sequences; ++k) {
    log_b.push_back(p.model.emission().log_likelihoods(p.sequences[k]));
    frames += static_cast<double>(log_b.back().rows());
  }
  for (auto _ : state) {
    for (std::size_t k = 0; k < sequences; ++k) {
      benchmark::DoNotOptimize(Decode(log_pi, log_A, log_b[k]));
    }
  }
  state.counters["frames/s"] = benchmark::Counter(frames * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}

void BM_EmissionLogLikelihoods(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  double frames = 0;
  for (const MatrixXd& s : p.sequences) frames += static_cast<double>(s.rows());
  for (auto _ : state) {
    for (const MatrixXd& s : p.sequences) {
      benchmark::DoNotOptimize(p.model.emission().log_likelihoods(s));
    }
  }
  state.counters["frames/s"] = benchmark::Counter(frames * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}

// Arguments: {size index (0 thesis, 1 corpus, 2 many states), threads or sequences}.
BENCHMARK(BM_BaumWelch)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime();
BENCHMARK(BM_BaumWelchPeakMemory)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaumWelchTextbook)
    ->Args({0, 7})
    ->Args({1, 5})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ViterbiKernel<duet::viterbi>)
    ->Name("BM_Viterbi")
    ->Args({0, 7})
    ->Args({1, 100})
    ->Args({2, 10})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ViterbiKernel<duet::textbook::viterbi>)
    ->Name("BM_ViterbiTextbook")
    ->Args({0, 7})
    ->Args({1, 10})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmissionLogLikelihoods)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
