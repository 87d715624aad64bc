#include "tracker_flags.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

namespace duet::cli {

BodyTrackerOptions TrackerFlags::to_options() const {
  BodyTrackerOptions options = tuning;
  options.annealing.layers = layers;
  options.annealing.particles = particles;
  options.annealing.threads = threads;
  options.annealing.seed = seed;
  return options;
}

void add_tracker_flags(CLI::App* command, TrackerFlags& flags) {
  BodyTrackerOptions& t = flags.tuning;
  command->add_option("--layers", flags.layers, "annealing layers M (default 10)");
  command->add_option("--particles", flags.particles, "particles per layer N (default 256)");
  command->add_option("--threads", flags.threads,
                      "threads for the particles (0 = all cores; results do not change)");
  command->add_option("--seed", flags.seed, "seed of the particle filter (default 1)");
  command->add_option("--edge-weight", t.edge_weight,
                      fmt::format("weight of the edge term (default {})", t.edge_weight));
  command->add_option("--region-weight", t.region_weight,
                      fmt::format("weight of the silhouette term (default {})", t.region_weight));
  command->add_option(
      "--coverage-weight", t.coverage_weight,
      fmt::format("weight of the share of the silhouette no cone covers (default {})",
                  t.coverage_weight));
  command->add_option(
      "--prior-weight", t.prior_weight,
      fmt::format("weight of the HMM state's -log density (default {})", t.prior_weight));
  command->add_option(
      "--prior-pull", t.prior_pull,
      fmt::format("fraction of the way to the next state's mean per frame (default {})",
                  t.prior_pull));
  command->add_option(
      "--ground-weight", t.ground_weight,
      fmt::format("weight of keeping the lowest foot at its first-frame height (default {})",
                  t.ground_weight));
  command->add_option(
      "--foot-weight", t.foot_weight,
      fmt::format("weight of keeping the body's lowest image point on the silhouette's foot "
                  "point in depth, on the floor; 0 = off (default {}; {} suits clean silhouettes)",
                  t.foot_weight, BodyTrackerOptions::kCleanSilhouetteFootWeight));
  command->add_option(
      "--velocity-gain", t.ground_velocity_gain,
      fmt::format("share of the person's recent ground step each frame starts from (constant "
                  "velocity: 1; default {} = off)",
                  t.ground_velocity_gain));
  command->add_option(
      "--scale-sigma", t.sigma_scale,
      fmt::format("diffusion of the person's size (x the model's) per frame, 0 = hold the start's "
                  "(default {})",
                  t.sigma_scale));
  command->add_option("--survival-rate", t.annealing.survival_rate,
                      fmt::format("annealing survival rate alpha in (0, 1) (default {})",
                                  t.annealing.survival_rate));
}

std::vector<std::string> annealing_flag_problems(int layers, int particles) {
  std::vector<std::string> problems;
  if (layers < 1 || layers > AnnealingOptions::kMaxLayers)
    problems.push_back(
        fmt::format("--layers must be in 1..{}, got {}", AnnealingOptions::kMaxLayers, layers));
  if (particles < AnnealingOptions::kMinParticles || particles > AnnealingOptions::kMaxParticles)
    problems.push_back(fmt::format("--particles must be in {}..{}, got {}",
                                   AnnealingOptions::kMinParticles, AnnealingOptions::kMaxParticles,
                                   particles));
  return problems;
}

void check_tracker_flags(const TrackerFlags& flags, std::string& problems) {
  for (const std::string& p : annealing_flag_problems(flags.layers, flags.particles))
    problems += "; " + p;
  if (flags.threads < 0)
    problems += fmt::format("; --threads must be ≥ 0 (0 = all cores), got {}", flags.threads);
  const BodyTrackerOptions& t = flags.tuning;
  for (const auto& [flag, value] :
       {std::pair{"--edge-weight", t.edge_weight}, std::pair{"--region-weight", t.region_weight},
        std::pair{"--coverage-weight", t.coverage_weight},
        std::pair{"--prior-weight", t.prior_weight}, std::pair{"--ground-weight", t.ground_weight},
        std::pair{"--scale-sigma", t.sigma_scale}, std::pair{"--foot-weight", t.foot_weight},
        std::pair{"--velocity-gain", t.ground_velocity_gain}}) {
    if (!(value >= 0.0) || !std::isfinite(value))
      problems += fmt::format("; {} must be finite and ≥ 0, got {}", flag, value);
  }
  if (!(t.prior_pull >= 0.0 && t.prior_pull <= 1.0))
    problems += fmt::format("; --prior-pull must be in [0, 1], got {}", t.prior_pull);
  if (!(t.annealing.survival_rate > 0.0 && t.annealing.survival_rate < 1.0))
    problems +=
        fmt::format("; --survival-rate must be in (0, 1), got {}", t.annealing.survival_rate);
}

}  // namespace duet::cli
