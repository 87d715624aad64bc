#include "tracker_flags.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "common.hpp"
#include "duet/io/error.hpp"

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
      "--velocity-delay", t.ground_velocity_delay_s,
      fmt::format("seconds after the start before --velocity-gain acts (default {})",
                  t.ground_velocity_delay_s));
  command->add_option(
      "--scale-sigma", t.sigma_scale,
      fmt::format("diffusion of the person's size (x the model's) per frame, 0 = hold the start's "
                  "(default {})",
                  t.sigma_scale));
  command->add_option("--survival-rate", t.annealing.survival_rate,
                      fmt::format("annealing survival rate alpha in (0, 1) (default {})",
                                  t.annealing.survival_rate));
}

namespace {
// The tracker's option fields as their flags are named.
std::string named_by_tracker_flags(const std::string& message) {
  return with_flag_names(message, {{"layers", "--layers"},
                                   {"particles", "--particles"},
                                   {"threads", "--threads"},
                                   {"survival rate", "--survival-rate"},
                                   {"edge weight", "--edge-weight"},
                                   {"region weight", "--region-weight"},
                                   {"coverage weight", "--coverage-weight"},
                                   {"prior weight", "--prior-weight"},
                                   {"prior pull", "--prior-pull"},
                                   {"ground weight", "--ground-weight"},
                                   {"foot weight", "--foot-weight"},
                                   {"ground velocity gain", "--velocity-gain"},
                                   {"ground velocity delay", "--velocity-delay"},
                                   {"scale sigma", "--scale-sigma"}});
}
}  // namespace

std::vector<std::string> annealing_flag_problems(int layers, int particles) {
  AnnealingOptions options;
  options.layers = layers;
  options.particles = particles;
  std::vector<std::string> problems;
  for (const std::string& p : options.problems()) problems.push_back(named_by_tracker_flags(p));
  return problems;
}

void check_tracker_flags(const TrackerFlags& flags, std::string& problems) {
  for (const std::string& p : flags.to_options().problems())
    problems += "; " + named_by_tracker_flags(p);
}

}  // namespace duet::cli
