// The body model's tables and the vertex computation.
//
// Segments. A list of head, upper torso, lower torso, shoulder line, hip line and six per side
// makes seventeen, while the thesis (§4.3, Fig. 4.5) and the header say sixteen. The hip line is
// the one left out: the lower-torso cone, whose pelvis radius (165 mm) exceeds the hip joints'
// half-spacing (≈ 90–100 mm), already covers it, whereas the shoulders (≈ 180 mm out) need
// their own segment to join the arms to the trunk.
//
// Built-in mappings (each vertex a weighted average of named points; choices written down):
//  cmu-bvh (Hahne's CMU BVH, points from forward_kinematics: a joint's point is its origin,
//    End Sites are "<parent>_End"):
//    head_top = Head_End; neck = Neck1 (top of the lower neck; CMU's Neck coincides with
//    Spine1 at shoulder level); chest = ½ Spine + ½ Spine1 (mid-sternum); pelvis = Hips;
//    shoulder = LeftArm; elbow = LeftForeArm; wrist = LeftHand (LeftFingerBase coincides with
//    it in these files); hand = LeftHandIndex1_End (end of the captured hand, ≈ 70 mm past the
//    wrist: CMU's fingers were not captured); hip = LeftUpLeg; knee = LeftLeg;
//    ankle = LeftFoot; toe = LeftToeBase_End (toe tip). Right side alike.
//  bandai-bvh (the Bandai Namco Research Motion Dataset's BVH, one skeleton for every take:
//    joint_Root, Hips, Spine, Chest, Neck, Head, Shoulder/UpperArm/LowerArm/Hand _L/_R,
//    UpperLeg/LowerLeg/Foot/Toes _L/_R; every End Site has a zero offset, so the head, hand
//    and toe tips are not in the file). Vertices are placed where the CMU mapping's are, so a
//    prior can pool both sets (heights from a standing frame of bow_normal_001, CMU's from
//    18_01): head_top = 3 Head − 2 Neck (the Neck → Head line carried on twice its 64 mm
//    length, ≈ 230 mm above the shoulders; CMU's Head_End is ≈ 225 mm above them);
//    neck = Neck (≈ 40 mm above the shoulders; CMU's Neck1 ≈ 50); chest = Chest (≈ 120 mm
//    below them; CMU's ≈ 100); pelvis = ½ Hips + ½ Spine (≈ 100 mm above the hip joints, as
//    CMU's Hips, 110: Bandai's Hips is only 22 mm above them); shoulder = UpperArm_L;
//    elbow = LowerArm_L; wrist = Hand_L; hand = 1.3 Hand_L − 0.3 LowerArm_L (the forearm
//    carried on 30 %, ≈ 67 mm past the wrist, as CMU's hand); hip = UpperLeg_L;
//    knee = LowerLeg_L; ankle = Foot_L; toe = 1.4 Toes_L − 0.4 Foot_L (the foot carried on
//    past the ball, ≈ 165 mm from the ankle; CMU's toe tip ≈ 170). _L is the left: walking
//    takes advance along the facing that (UpperLeg_L − UpperLeg_R) × up gives. Right alike.
//  cmu-asf (asf_amc.hpp's skeleton: joint b sits at the *start* of bone b, leaf bones get an
//    End Site "<bone>_End" — the same structure as Hahne's BVH, bone for joint): head_top =
//    head_End; neck = upperneck; chest = ½ upperback + ½ thorax; pelvis = root;
//    shoulder = lhumerus; elbow = lradius; wrist = lwrist; hand = lfingers_End;
//    hip = lfemur; knee = ltibia; ankle = lfoot; toe = ltoes_End. Right side alike.
//  hhi (hhi.hpp's names; a Kinect-style skeleton): chest = torso (the sensor's torso joint is
//    mid-trunk, ≈ 110–220 mm below the shoulders in these files, not at the pelvis);
//    head_top = head (the sensor's head joint is the head's centre: the nearest vertex);
//    neck = ½ shoulder_3 + ½ shoulder_4; shoulder/elbow = shoulder_3/elbow_5 (left) and
//    shoulder_4/elbow_6 (right); wrist = hand_7 / hand_8 (the sensor's hand joint lies at
//    the wrist end of the forearm: elbow–hand ≈ 230–280 mm), so the forearm segment exists;
//    no hand, pelvis or leg vertices.
//    The side: the README leaves it open. Side 3 is taken as the left because, if the sensor
//    frame is right-handed (y up), then in every one of the 36 recordings the facing that
//    (shoulder_3 − shoulder_4) × up gives points at the partner (cosine 0.68–1.0 at frame 10);
//    if the frame is mirrored, the sides swap. Nothing in duet depends on it but drawing.
//  vertices: each vertex from the point of the same name.
#include "duet/body/body_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet {
namespace {

using Sources = std::vector<std::pair<std::string, double>>;
using V = BodyVertex;

int to_int(BodyVertex v) { return static_cast<int>(v); }

// Per side: shoulder, elbow, wrist, hand, hip, knee, ankle, toe.
constexpr std::array<V, 8> kLeftSide = {V::LeftShoulder, V::LeftElbow, V::LeftWrist, V::LeftHand,
                                        V::LeftHip,      V::LeftKnee,  V::LeftAnkle, V::LeftToe};
constexpr std::array<V, 8> kRightSide = {V::RightShoulder, V::RightElbow, V::RightWrist,
                                         V::RightHand,     V::RightHip,   V::RightKnee,
                                         V::RightAnkle,    V::RightToe};

// One table of a mapping's limbs, filled for both sides from per-side names ("" = absent).
void set_sides(VertexMapping& m, const std::array<std::string, 8>& left,
               const std::array<std::string, 8>& right) {
  for (std::size_t i = 0; i < 8; ++i) {
    if (!left[i].empty()) m.sources[to_int(kLeftSide[i])] = {{left[i], 1.0}};
    if (!right[i].empty()) m.sources[to_int(kRightSide[i])] = {{right[i], 1.0}};
  }
}

std::array<std::string, 8> bvh_side(const std::string& s) {
  return {s + "Arm",   s + "ForeArm", s + "Hand", s + "HandIndex1_End",
          s + "UpLeg", s + "Leg",     s + "Foot", s + "ToeBase_End"};
}
std::array<std::string, 8> asf_side(const std::string& s) {
  return {s + "humerus", s + "radius", s + "wrist", s + "fingers_End",
          s + "femur",   s + "tibia",  s + "foot",  s + "toes_End"};
}

VertexMapping make_cmu_bvh() {
  VertexMapping m;
  m.name = "cmu-bvh";
  m.sources[to_int(V::HeadTop)] = {{"Head_End", 1.0}};
  m.sources[to_int(V::Neck)] = {{"Neck1", 1.0}};
  m.sources[to_int(V::Chest)] = {{"Spine", 0.5}, {"Spine1", 0.5}};
  m.sources[to_int(V::Pelvis)] = {{"Hips", 1.0}};
  set_sides(m, bvh_side("Left"), bvh_side("Right"));
  return m;
}

VertexMapping make_bandai_bvh() {
  VertexMapping m;
  m.name = "bandai-bvh";
  m.sources[to_int(V::HeadTop)] = {{"Head", 3.0}, {"Neck", -2.0}};
  m.sources[to_int(V::Neck)] = {{"Neck", 1.0}};
  m.sources[to_int(V::Chest)] = {{"Chest", 1.0}};
  m.sources[to_int(V::Pelvis)] = {{"Hips", 0.5}, {"Spine", 0.5}};
  for (const auto& [side, vertices] :
       {std::pair{std::string("_L"), kLeftSide}, std::pair{std::string("_R"), kRightSide}}) {
    auto set = [&m](V v, Sources sources) { m.sources[to_int(v)] = std::move(sources); };
    set(vertices[0], {{"UpperArm" + side, 1.0}});
    set(vertices[1], {{"LowerArm" + side, 1.0}});
    set(vertices[2], {{"Hand" + side, 1.0}});
    set(vertices[3], {{"Hand" + side, 1.3}, {"LowerArm" + side, -0.3}});
    set(vertices[4], {{"UpperLeg" + side, 1.0}});
    set(vertices[5], {{"LowerLeg" + side, 1.0}});
    set(vertices[6], {{"Foot" + side, 1.0}});
    set(vertices[7], {{"Toes" + side, 1.4}, {"Foot" + side, -0.4}});
  }
  return m;
}

VertexMapping make_cmu_asf() {
  VertexMapping m;
  m.name = "cmu-asf";
  m.sources[to_int(V::HeadTop)] = {{"head_End", 1.0}};
  m.sources[to_int(V::Neck)] = {{"upperneck", 1.0}};
  m.sources[to_int(V::Chest)] = {{"upperback", 0.5}, {"thorax", 0.5}};
  m.sources[to_int(V::Pelvis)] = {{"root", 1.0}};
  set_sides(m, asf_side("l"), asf_side("r"));
  return m;
}

VertexMapping make_hhi() {
  VertexMapping m;
  m.name = "hhi";
  m.sources[to_int(V::HeadTop)] = {{"head", 1.0}};
  m.sources[to_int(V::Neck)] = {{"shoulder_3", 0.5}, {"shoulder_4", 0.5}};
  m.sources[to_int(V::Chest)] = {{"torso", 1.0}};
  set_sides(m, {"shoulder_3", "elbow_5", "hand_7", "", "", "", "", ""},
            {"shoulder_4", "elbow_6", "hand_8", "", "", "", "", ""});
  return m;
}

VertexMapping make_identity(const std::set<std::string>* only) {
  VertexMapping m;
  m.name = "vertices";
  for (int v = 0; v < kBodyVertexCount; ++v) {
    std::string name(body_vertex_names()[static_cast<std::size_t>(v)]);
    if (!only || only->count(name)) m.sources[v] = {{name, 1.0}};
  }
  return m;
}

int vertex_from_name(std::string_view name) {
  for (int v = 0; v < kBodyVertexCount; ++v) {
    if (body_vertex_names()[static_cast<std::size_t>(v)] == name) return v;
  }
  return -1;
}

int segment_from_name(std::string_view name) {
  for (int s = 0; s < kBodySegmentCount; ++s) {
    if (body_segments()[static_cast<std::size_t>(s)].name == name) return s;
  }
  return -1;
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::string text = text_table::read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(path.string(), {{}, static_cast<std::int64_t>(e.byte)},
                     fmt::format("expected JSON ({})", e.what()));
  }
}

}  // namespace

const std::array<std::string_view, kBodyVertexCount>& body_vertex_names() {
  static constexpr std::array<std::string_view, kBodyVertexCount> names = {
      "head_top",    "neck",       "chest",      "pelvis",         "left_shoulder",
      "left_elbow",  "left_wrist", "left_hand",  "right_shoulder", "right_elbow",
      "right_wrist", "right_hand", "left_hip",   "left_knee",      "left_ankle",
      "left_toe",    "right_hip",  "right_knee", "right_ankle",    "right_toe"};
  return names;
}

const std::array<BodySegment, kBodySegmentCount>& body_segments() {
  static constexpr std::array<BodySegment, kBodySegmentCount> segments = {{
      {V::Neck, V::HeadTop, "head"},
      {V::Neck, V::Chest, "upper_torso"},
      {V::Chest, V::Pelvis, "lower_torso"},
      {V::LeftShoulder, V::RightShoulder, "shoulder_line"},
      {V::LeftShoulder, V::LeftElbow, "left_upper_arm"},
      {V::LeftElbow, V::LeftWrist, "left_forearm"},
      {V::LeftWrist, V::LeftHand, "left_hand"},
      {V::RightShoulder, V::RightElbow, "right_upper_arm"},
      {V::RightElbow, V::RightWrist, "right_forearm"},
      {V::RightWrist, V::RightHand, "right_hand"},
      {V::LeftHip, V::LeftKnee, "left_thigh"},
      {V::LeftKnee, V::LeftAnkle, "left_shin"},
      {V::LeftAnkle, V::LeftToe, "left_foot"},
      {V::RightHip, V::RightKnee, "right_thigh"},
      {V::RightKnee, V::RightAnkle, "right_shin"},
      {V::RightAnkle, V::RightToe, "right_foot"},
  }};
  return segments;
}

VertexMapping builtin_vertex_mapping(const std::string& name) {
  if (name == "cmu-bvh") return make_cmu_bvh();
  if (name == "cmu-asf") return make_cmu_asf();
  if (name == "bandai-bvh") return make_bandai_bvh();
  if (name == "hhi") return make_hhi();
  if (name == "vertices") return make_identity(nullptr);
  throw InvalidArgument(
      fmt::format("unknown body mapping '{}' (built in: cmu-bvh, cmu-asf, bandai-bvh, hhi, "
                  "vertices)",
                  name));
}

std::optional<VertexMapping> find_vertex_mapping(const std::vector<std::string>& point_names) {
  const std::set<std::string> names(point_names.begin(), point_names.end());
  std::vector<VertexMapping> candidates = {make_cmu_bvh(), make_cmu_asf(), make_bandai_bvh(),
                                           make_hhi()};
  // A clip of vertices (possibly a partial body) maps to the vertices it holds.
  candidates.push_back(make_identity(&names));
  std::optional<VertexMapping> best;
  int best_count = 0;
  for (auto& candidate : candidates) {
    int count = 0;
    bool fits = true;
    for (const auto& sources : candidate.sources) {
      for (const auto& [point, weight] : sources) fits = fits && names.count(point) > 0;
      count += sources.empty() ? 0 : 1;
    }
    if (fits && count > best_count) {
      best_count = count;
      best = std::move(candidate);
    }
  }
  return best;
}

VertexMapping read_vertex_mapping(const std::filesystem::path& path) {
  const nlohmann::json json = read_json(path);
  const std::string source = path.string();
  auto fail = [&](const std::string& expected) { throw ParseError(source, {}, expected); };
  if (!json.is_object() || !json.contains("vertices") || !json["vertices"].is_object()) {
    fail("expected a JSON object with a \"vertices\" object");
  }
  VertexMapping m;
  m.name = json.contains("name") && json["name"].is_string() ? json["name"].get<std::string>()
                                                             : path.stem().string();
  for (const auto& [vertex, sources] : json["vertices"].items()) {
    const int v = vertex_from_name(vertex);
    if (v < 0) fail(fmt::format("expected a body vertex name, got \"{}\"", vertex));
    if (!sources.is_object() || sources.empty()) {
      fail(fmt::format("expected vertex \"{}\" to map point names to weights", vertex));
    }
    double total = 0.0;
    for (const auto& [point, weight] : sources.items()) {
      if (!weight.is_number() || !std::isfinite(weight.get<double>())) {
        fail(fmt::format("expected a finite weight for \"{}\" of vertex \"{}\"", point, vertex));
      }
      m.sources[v].emplace_back(point, weight.get<double>());
      total += weight.get<double>();
    }
    // Weights sum to one so a vertex is a point of the body, not a scaled one.
    if (std::abs(total - 1.0) > 1e-6) {
      fail(fmt::format("expected the weights of vertex \"{}\" to sum to 1, got {}", vertex, total));
    }
  }
  return m;
}

void write_vertex_mapping(const std::filesystem::path& path, const VertexMapping& mapping) {
  nlohmann::ordered_json json;
  json["name"] = mapping.name;
  json["vertices"] = nlohmann::ordered_json::object();
  for (int v = 0; v < kBodyVertexCount; ++v) {
    if (mapping.sources[v].empty()) continue;
    auto& entry = json["vertices"][std::string(body_vertex_names()[static_cast<std::size_t>(v)])];
    entry = nlohmann::ordered_json::object();
    for (const auto& [point, weight] : mapping.sources[v]) entry[point] = weight;
  }
  const std::string text = json.dump(2) + "\n";
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

MotionClip body_vertices(const MotionClip& clip, const VertexMapping& mapping) {
  validate(clip, "body vertices");
  MotionClip out;
  out.fps = clip.fps;
  std::vector<std::vector<std::pair<Eigen::Index, double>>> resolved;
  std::string missing;
  for (int v = 0; v < kBodyVertexCount; ++v) {
    if (mapping.sources[v].empty()) continue;
    out.point_names.emplace_back(body_vertex_names()[static_cast<std::size_t>(v)]);
    auto& sources = resolved.emplace_back();
    for (const auto& [point, weight] : mapping.sources[v]) {
      const Eigen::Index p = clip.index_of(point);
      if (p < 0) missing += fmt::format("{}'{}'", missing.empty() ? "" : ", ", point);
      sources.emplace_back(p, weight);
    }
  }
  if (!missing.empty()) {
    throw InvalidArgument(
        fmt::format("body mapping '{}': the clip lacks point(s) {}", mapping.name, missing));
  }
  out.positions_mm = Eigen::MatrixXd::Zero(clip.frames(), 3 * out.points());
  // Column blocks over all frames at once: each source adds w · (frames × 3) in one pass.
  for (std::size_t v = 0; v < resolved.size(); ++v) {
    auto target = out.positions_mm.middleCols<3>(3 * static_cast<Eigen::Index>(v));
    for (const auto& [p, weight] : resolved[v]) {
      target += weight * clip.positions_mm.middleCols<3>(3 * p);
    }
  }
  return out;
}

BodySize default_body_size(double height_mm) {
  if (!(height_mm > 0.0) || !std::isfinite(height_mm)) {
    throw InvalidArgument(fmt::format("body height must be positive, got {} mm", height_mm));
  }
  // Radii (mm) at 1750 mm height, (at `from`, at `to`) per segment in body_segments() order.
  // Rounded from the ANSUR 1988 survey means (Gordon et al. 1989, NATICK/TR-89/044), men and
  // women averaged: limb radii are circumference / 2π (biceps ≈ 310 → 50, elbow ≈ 260 → 40,
  // wrist ≈ 170 → 27, thigh ≈ 570 → 85 at the hip, knee ≈ 380 → 55, ankle ≈ 220 → 35); head
  // and trunk radii are half breadths (head ≈ 155 → 80, neck ≈ 120 → 60, chest ≈ 300 → 150,
  // hip ≈ 330 → 165), since a cone's silhouette is its width. Hands and feet are half their
  // breadth (≈ 85 and 95 mm) tapered. Approximate by design: the tracker refines the fit.
  static constexpr std::array<std::pair<double, double>, kBodySegmentCount> kRadii1750 = {{
      {60, 80},    // head
      {70, 150},   // upper_torso
      {150, 165},  // lower_torso
      {55, 55},    // shoulder_line
      {50, 40},    // left_upper_arm
      {40, 27},    // left_forearm
      {30, 38},    // left_hand
      {50, 40},    // right_upper_arm
      {40, 27},    // right_forearm
      {30, 38},    // right_hand
      {85, 55},    // left_thigh
      {55, 35},    // left_shin
      {40, 30},    // left_foot
      {85, 55},    // right_thigh
      {55, 35},    // right_shin
      {40, 30},    // right_foot
  }};
  BodySize size;
  size.height_mm = height_mm;
  const double scale = height_mm / 1750.0;
  for (int s = 0; s < kBodySegmentCount; ++s) {
    size.radii_mm[s] = {kRadii1750[s].first * scale, kRadii1750[s].second * scale};
  }
  return size;
}

BodySize read_body_size(const std::filesystem::path& path) {
  const nlohmann::json json = read_json(path);
  const std::string source = path.string();
  auto fail = [&](const std::string& expected) { throw ParseError(source, {}, expected); };
  if (!json.is_object() || !json.contains("height_mm") || !json["height_mm"].is_number()) {
    fail("expected a JSON object with a number \"height_mm\"");
  }
  const double height = json["height_mm"].get<double>();
  if (!(height > 0.0) || !std::isfinite(height) || height > 3000.0) {
    fail(fmt::format("expected height_mm in (0, 3000], got {}", height));
  }
  // Segments the file leaves out keep the default radii for its height.
  BodySize size = default_body_size(height);
  if (json.contains("segments")) {
    if (!json["segments"].is_object()) fail("expected \"segments\" to be an object");
    for (const auto& [name, radii] : json["segments"].items()) {
      const int s = segment_from_name(name);
      if (s < 0) fail(fmt::format("expected a body segment name, got \"{}\"", name));
      if (!radii.is_array() || radii.size() != 2 || !radii[0].is_number() ||
          !radii[1].is_number()) {
        fail(fmt::format("expected segment \"{}\" as [radius_from_mm, radius_to_mm]", name));
      }
      const double a = radii[0].get<double>();
      const double b = radii[1].get<double>();
      if (!(a >= 0.0) || !(b >= 0.0) || !std::isfinite(a) || !std::isfinite(b) || a > 1000.0 ||
          b > 1000.0) {
        fail(fmt::format("expected radii of \"{}\" in [0, 1000] mm, got [{}, {}]", name, a, b));
      }
      size.radii_mm[s] = {a, b};
    }
  }
  return size;
}

void write_body_size(const std::filesystem::path& path, const BodySize& size) {
  nlohmann::ordered_json json;
  json["height_mm"] = size.height_mm;
  json["segments"] = nlohmann::ordered_json::object();
  for (int s = 0; s < kBodySegmentCount; ++s) {
    json["segments"][std::string(body_segments()[s].name)] = {size.radii_mm[s].first,
                                                              size.radii_mm[s].second};
  }
  const std::string text = json.dump(2) + "\n";
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

Eigen::VectorXd mean_vertex_error_mm(const MotionClip& estimate, const MotionClip& truth) {
  if (estimate.frames() != truth.frames()) {
    throw DimensionError("vertex error: frames of the estimate vs the truth", truth.frames(),
                         estimate.frames());
  }
  std::vector<std::pair<Eigen::Index, Eigen::Index>> common;
  for (Eigen::Index p = 0; p < estimate.points(); ++p) {
    const Eigen::Index q = truth.index_of(estimate.point_names[static_cast<std::size_t>(p)]);
    if (q >= 0) common.emplace_back(p, q);
  }
  if (common.empty()) {
    throw InvalidArgument("vertex error: the estimate and the truth share no vertex names");
  }
  Eigen::VectorXd error(estimate.frames());
  for (Eigen::Index f = 0; f < estimate.frames(); ++f) {
    double sum = 0.0;
    int count = 0;
    for (const auto& [p, q] : common) {
      const double d = (estimate.point(f, p) - truth.point(f, q)).norm();
      // A vertex missing (NaN) in either clip at this frame is left out of that frame's mean.
      if (std::isfinite(d)) {
        sum += d;
        ++count;
      }
    }
    error[f] = count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
  }
  return error;
}

}  // namespace duet
