// The body model (thesis §4.3, Fig. 4.5; docs/body.md): 20 vertices joined by 16 truncated cones.
// Vertices come from any point set through a weighted-average mapping; cone radii from a body
// size scaled by height. The same model renders silhouettes, draws the character, measures error.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "duet/io/motion_clip.hpp"

namespace duet {

inline constexpr int kBodyVertexCount = 20;
inline constexpr int kBodySegmentCount = 16;

/// The 20 vertices, in this order (the index is the vertex's number everywhere in duet).
enum class BodyVertex : int {
  HeadTop,
  Neck,
  Chest,
  Pelvis,
  LeftShoulder,
  LeftElbow,
  LeftWrist,
  LeftHand,
  RightShoulder,
  RightElbow,
  RightWrist,
  RightHand,
  LeftHip,
  LeftKnee,
  LeftAnkle,
  LeftToe,
  RightHip,
  RightKnee,
  RightAnkle,
  RightToe,
};

/// Snake-case names used as point names of a vertex clip: "head_top", "neck", …, "right_toe".
const std::array<std::string_view, kBodyVertexCount>& body_vertex_names();

/// A segment: a truncated cone from vertex `from` to vertex `to`.
struct BodySegment {
  BodyVertex from;
  BodyVertex to;
  std::string_view name;  ///< "head", "upper_torso", …, "left_upper_arm", …, "right_foot"
};
/// The 16 segments: head, upper torso, lower torso, shoulder line, and per side upper arm,
/// forearm, hand, thigh, shin, foot (no hip line: docs/body.md §Segments).
const std::array<BodySegment, kBodySegmentCount>& body_segments();

/// How each vertex is computed from a clip's points: a weighted average of named points
/// (weights sum to 1). A vertex with no sources is absent (a partial body, e.g. hhi's 8 joints).
struct VertexMapping {
  std::string name;  ///< "cmu-bvh", "cmu-asf", "bandai-bvh", "hhi", or a file's name
  std::array<std::vector<std::pair<std::string, double>>, kBodyVertexCount> sources;
  bool has(BodyVertex v) const { return !sources[static_cast<int>(v)].empty(); }
};

/// Built-in mappings: "cmu-bvh" (CMU BVH joint names), "cmu-asf" (CMU ASF bone names),
/// "bandai-bvh" (the Bandai Namco Research Motion Dataset's BVH joint names), "hhi" (the 8
/// upper-body joints, named as the point-text reader names them), "vertices" (a clip that already
/// holds the 20 vertex names). Throws InvalidArgument for an unknown name.
VertexMapping builtin_vertex_mapping(const std::string& name);
/// The built-in mapping whose point names all occur in `point_names` and that covers the most
/// vertices; nullopt when none fits.
std::optional<VertexMapping> find_vertex_mapping(const std::vector<std::string>& point_names);
/// Reads / writes a mapping file (JSON: {"name":…, "vertices": {"head_top": {"Head_End": 1.0},
/// …}}).
VertexMapping read_vertex_mapping(const std::filesystem::path& path);
void write_vertex_mapping(const std::filesystem::path& path, const VertexMapping& mapping);

/// The vertex positions of every frame: a clip whose points are the present vertices, named
/// by body_vertex_names(), in vertex order. Throws InvalidArgument when a source point is missing.
MotionClip body_vertices(const MotionClip& clip, const VertexMapping& mapping);

/// Radii of every segment at its two ends, in mm, for a person of `height_mm`.
struct BodySize {
  double height_mm = 1750.0;
  std::array<std::pair<double, double>, kBodySegmentCount> radii_mm{};  ///< (at from, at to)
};
/// Default adult radii, scaled linearly by height / 1750 mm.
BodySize default_body_size(double height_mm = 1750.0);
BodySize read_body_size(const std::filesystem::path& path);
void write_body_size(const std::filesystem::path& path, const BodySize& size);

/// Per-frame mean Euclidean distance (mm) over the vertices present in both clips (equal frame
/// counts required) — the tracking error of thesis §5.3.6 (MPJPE). Throws DimensionError on a
/// length mismatch.
Eigen::VectorXd mean_vertex_error_mm(const MotionClip& estimate, const MotionClip& truth);

}  // namespace duet
