// The particle filter's command-line settings, shared by `duet track` and `duet eval track`
// (thesis §5.2; docs/track.md): the thesis's M × N, threads and seed, and the energy's weights for
// tuning.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "duet/track/body_tracker.hpp"

namespace duet::cli {

struct TrackerFlags {
  int layers = 10;
  int particles = 256;
  int threads = 0;  // 0: all cores
  std::uint64_t seed = 1;
  BodyTrackerOptions tuning;  // the weights and the survival rate; annealing filled in later
  /// The options the flags give (threads 0 resolved by the filter).
  BodyTrackerOptions to_options() const;
};

/// --layers, --particles, --threads, --seed, and --edge-weight, --region-weight,
/// --coverage-weight, --prior-weight, --prior-pull, --ground-weight, --foot-weight,
/// --velocity-gain, --velocity-delay, --scale-sigma,
/// --survival-rate.
void add_tracker_flags(CLI::App* command, TrackerFlags& flags);
/// Appends "; …" for every setting out of range: the library's checks (BodyTrackerOptions::
/// validate), told with the flags' names.
void check_tracker_flags(const TrackerFlags& flags, std::string& problems);
/// --layers and --particles against the annealing filter's own bounds (AnnealingOptions), one
/// message each; empty when both are inside.
std::vector<std::string> annealing_flag_problems(int layers, int particles);

}  // namespace duet::cli
