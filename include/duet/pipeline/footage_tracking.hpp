// Tracking one person through a whole video or folder of frames (thesis ch. 5; docs/pipeline.md):
// the footage opened, the background model trained, a TrackingSession run over every frame, the
// poses gathered — what `duet track` and the Python module's duet.track do in one call.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/motion_model.hpp"
#include "duet/pipeline/tracking_session.hpp"
#include "duet/vision/background.hpp"
#include "duet/vision/camera.hpp"

namespace duet {

struct FootageTrackingOptions {
  /// A video, or a folder of images in name order (FrameSource).
  std::filesystem::path footage;
  /// true: the footage's frames are silhouettes (white on black), used as they are.
  bool silhouettes = false;
  /// The background model and what it is trained on (by default a robust fit to frames spread
  /// over the footage itself); unused for silhouettes.
  BackgroundModelOptions background_model;
  /// Frame rate of a folder of images (frames/s), and of a video when `fps_overrides_video`
  /// (a video header can be wrong: vtest.avi's says 10 for footage shot at 7).
  double fps = 30.0;
  bool fps_overrides_video = false;
  long start_frame = 0;  ///< tracking starts at this frame of the footage; outputs begin there
  long max_frames = 0;   ///< stop after this many frames (0: all)
  /// The session; its `fps` is set to the footage's rate and `edges_from_frame` is taken as
  /// false for silhouettes.
  TrackingSessionOptions session;
  /// Every problem, each starting with its field's name (nested options: "session: …",
  /// "background_model: …").
  std::vector<std::string> problems() const;
  /// Throws InvalidArgument listing every problem.
  void validate() const;
};

/// The poses tracked, both clips at the footage's rate in world mm.
struct FootageTrack {
  MotionClip points;     ///< the motion model's full point set (the pose vector later stages read)
  MotionClip vertices;   ///< the 20 body vertices (body_vertex_names(); NaN where unmapped)
  double fps = 0.0;      ///< the footage's rate
  long evaluations = 0;  ///< energy evaluations of every frame
  double tracking_seconds = 0.0;  ///< in the annealed search alone
  double loop_seconds = 0.0;      ///< the whole loop over the frames (reading them included)
  std::optional<AutomaticStart> automatic_start;  ///< how the start was found, if it was
};

/// Where the loop stands after a frame.
struct FootageProgress {
  long frames_done = 0;
  long frames_expected = -1;  ///< −1 when the footage does not say
  double fps = 0.0;           ///< the footage's rate
};

/// Called after each tracked frame, in order.
using TrackedFrameCallback =
    std::function<void(const SessionFrame& frame, const FootageProgress& progress)>;

/// Tracks the footage's person. Throws InvalidArgument (bad options; a start frame past the end;
/// footage with no frames), DimensionError (frames not of the camera's size), the readers'
/// ParseError / IoError, and the session's errors.
FootageTrack track_footage(const Camera& camera, MotionModel model,
                           const FootageTrackingOptions& options,
                           const TrackedFrameCallback& on_frame = {});

}  // namespace duet
