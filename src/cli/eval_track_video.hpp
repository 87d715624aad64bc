// `duet eval track --video V --camera CAM --truth GT.txt --model M`: the tracker on real video
// scored against annotated people (pipeline/video_evaluation.hpp) — the real-video mode of `eval
// track`, whose synthetic mode is in eval_track.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tracker_flags.hpp"

namespace duet::cli {

struct VideoEvalFlags {
  std::string video;
  std::string truth;
  std::string csv;
  std::string overlay;
  std::string persons;
  std::optional<double> fps;     // given: overrides the truth's and the header's rate
  std::optional<double> follow;  // given: the region's margin; default the library's
  bool requested() const { return !video.empty() || !truth.empty(); }
};

/// --video, --truth, --fps, --persons, --follow, --csv, --overlay.
void add_video_eval_flags(CLI::App* command, VideoEvalFlags& flags);

/// The settings `eval track` shares between its modes.
struct VideoEvalShared {
  std::string camera;
  std::string model;
  TrackerFlags tracker;
  long frames = 0;  // per person; 0: the whole stay
  bool json = false;
  std::vector<std::string> synthetic_flags_given;  // flags of the synthetic mode on the line
};

/// Validates, tracks, prints the table (or JSON), writes --csv and --overlay.
void run_video_eval(const VideoEvalFlags& flags, const VideoEvalShared& shared);

}  // namespace duet::cli
