// MotionClip: the value type every stage passes around — named 3D points over time, in
// millimetres, world frame Y up (docs/io.md).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace duet {

/// A sequence of poses of one person.
///
/// Layout: `positions_mm` has one row per frame and 3·P columns, point p's x, y, z in columns
/// 3p, 3p+1, 3p+2 — exactly the thesis's pose vector x = (x1,y1,z1,…,xP,yP,zP). A missing
/// coordinate (a marker gap) is NaN; gap_fill() replaces them and reports what it filled.
/// Invariants: positions_mm.cols() == 3 * point_names.size(); fps > 0; names are unique.
struct MotionClip {
  std::vector<std::string> point_names;
  double fps = 30.0;
  Eigen::MatrixXd positions_mm;

  Eigen::Index frames() const { return positions_mm.rows(); }
  Eigen::Index points() const { return static_cast<Eigen::Index>(point_names.size()); }
  double duration_s() const { return frames() > 0 ? static_cast<double>(frames()) / fps : 0.0; }

  /// The position of point p at frame f.
  Eigen::Vector3d point(Eigen::Index f, Eigen::Index p) const {
    return positions_mm.row(f).segment<3>(3 * p).transpose();
  }
  /// Index of the named point, or -1.
  Eigen::Index index_of(const std::string& name) const;
};

/// Throws InvalidArgument if the clip breaks its invariants (sizes, fps, duplicate names).
void validate(const MotionClip& clip, const std::string& what);

/// Makes repeated point names unique, in place, the way every marker reader does it: the first
/// occurrence keeps its name and each later one becomes "<name>_<k>" with the smallest k >= 2
/// that is neither a name in the list nor one given before ("RKNE", "RKNE" -> "RKNE",
/// "RKNE_2"; with a real "RKNE_2" in the list the repeat becomes "RKNE_3"). Columns keep their
/// order. Returns one line naming each repeated name, how often it occurs and what its repeats
/// became ("RKNE (2x: RKNE_2)"), or nothing when the names were unique.
std::vector<std::string> make_point_names_unique(std::vector<std::string>& names);

}  // namespace duet
