// The browser viewer page (docs/cli.md §Pages): people's motion and optional per-frame error
// curves written as one self-contained HTML file that plays them in 3D (three.js, uPlot; the
// bundle of web/src/viewer.js). Used by `duet view` and by `duet demo`.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/skeleton.hpp"

namespace duet::cli {

/// One person of the scene. `clip`: mm, world frame, +Y up; NaN coordinates are missing points
/// (not drawn in that frame). `colour`: CSS "#rrggbb"; empty picks the person's default (blue,
/// orange, green, …). `skeleton`: where the points are a skeleton's joints (BVH/AMC), its parent
/// links become the bones when the points are not the body model's vertices.
struct ViewerPerson {
  std::string name;
  std::string colour;
  MotionClip clip;
  std::optional<Skeleton> skeleton;
};

/// One error curve: a value per frame (mm), NaN for a frame without one.
struct ViewerSeries {
  std::string name;
  std::vector<double> values;
};

/// What the page shows. `fps`: the playback rate, 0 for the first person's rate; a clip at
/// another rate is resampled to it. At least one and at most 8 people.
struct ViewerScene {
  std::string title = "duet viewer";
  double fps = 0.0;
  std::vector<ViewerPerson> people;
  std::string error_label = "error (mm)";
  std::vector<ViewerSeries> errors;
};

/// What was written, for the command's report.
struct ViewerPageSummary {
  Eigen::Index frames = 0;  ///< frames the page plays: the shortest clip's
  double fps = 0.0;
  std::vector<std::size_t> bones;  ///< bones drawn per person (0: points only)
  std::vector<std::string> notes;  ///< what the page also says: lengths cut, rates resampled
  std::uintmax_t bytes = 0;        ///< size of the page
};

/// The bones to draw between a clip's points, as index pairs: the body model's segments
/// (body_segments()) and the hip line (left_hip–right_hip, docs/body.md §Segments) when every point
/// is a body vertex (body_vertex_names(); a bone with a missing end is left out), 17 for a whole
/// body; else the parent links of `skeleton` between points it names; else, for hhi's 8 joints
/// (torso, head, shoulder_3, …, hand_8), torso–head, torso–shoulders, shoulder–elbow–hand;
/// else none (points only).
std::vector<std::array<int, 2>> viewer_bones(const MotionClip& clip, const Skeleton* skeleton);

/// The page's DUET_DATA (see web/src/viewer.js): coordinates rounded to 0.1 mm, errors to
/// 0.01 mm, missing values null (never NaN). Clips of different lengths are cut to the shortest
/// and the page says so; `summary` (if given) receives the frames, bones and notes.
/// Throws InvalidArgument for no people, more than 8, an empty clip, a bad colour or fps.
std::string viewer_data_json(const ViewerScene& scene, ViewerPageSummary* summary = nullptr);

/// Writes the page atomically (nothing is left at `path` on an error) and says what it wrote.
/// Throws as viewer_data_json, or InvalidArgument when duet was built without the viewer bundle.
ViewerPageSummary write_viewer_page(const std::string& path, const ViewerScene& scene);

/// Reads per-frame error curves from a CSV: a header row naming one column per series (an
/// optional first column `frame` holding 0, 1, 2, … is the frame number), then one row a frame;
/// empty or `nan` fields are missing. This is what `duet eval respond --plot` writes. A trailing
/// "_mm" of a column name is dropped from the series name. Throws ParseError (file, line, what
/// was expected) and IoError when the file cannot be read.
std::vector<ViewerSeries> read_error_series_csv(const std::filesystem::path& path);

}  // namespace duet::cli
