#include "duet/io/asf_amc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "duet/io/error.hpp"
#include "duet/io/pose_csv.hpp"
#include "duet/io/text_table.hpp"

namespace duet {
namespace {

constexpr double kMmPerInch = 25.4;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// Splits text into lines (LF or CRLF) and whitespace-separated tokens, counting 1-based lines.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  /// The next line that is neither blank nor a '#' comment; false at the end.
  bool next(std::vector<std::string_view>& tokens) {
    while (pos_ < text_.size()) {
      const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
      std::string_view line = text_.substr(pos_, end - pos_);
      last_start_ = pos_;
      pos_ = end + 1;
      ++line_;
      tokens.clear();
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) tokens.push_back(line.substr(start, i - start));
      }
      if (!tokens.empty() && tokens[0][0] != '#') return true;
    }
    tokens.clear();
    return false;
  }
  /// Puts the line last returned back, so the next call returns it again.
  void unread() {
    pos_ = last_start_;
    --line_;
  }
  std::int64_t line() const { return line_; }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
  }
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t last_start_ = 0;
  std::int64_t line_ = 0;
};

[[noreturn]] void fail(const std::string& source, std::int64_t line, const std::string& expected,
                       bool lenient_could_read = false) {
  throw ParseError(source, FileLocation{line, std::nullopt}, expected, lenient_could_read);
}

/// A number in the text readers' grammar; `allow_inf` for ASF limits, which may be "inf".
std::optional<double> to_number(std::string_view token, bool allow_inf = false) {
  if (allow_inf) {
    if (token == "inf" || token == "+inf") return std::numeric_limits<double>::infinity();
    if (token == "-inf") return -std::numeric_limits<double>::infinity();
  }
  return text_table::finite_number(token);
}

double number_at(const std::vector<std::string_view>& tokens, std::size_t i,
                 const std::string& source, std::int64_t line, const char* what) {
  if (i >= tokens.size()) fail(source, line, fmt::format("expected {}, found end of line", what));
  const auto value = to_number(tokens[i]);
  if (!value)
    fail(source, line, fmt::format("expected {} (a finite number), found '{}'", what, tokens[i]));
  return *value;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Eigen::Matrix3d elementary(char axis, double angle_rad) {
  const Eigen::Vector3d unit = axis == 'x'   ? Eigen::Vector3d::UnitX()
                               : axis == 'y' ? Eigen::Vector3d::UnitY()
                                             : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(angle_rad, unit).toRotationMatrix();
}

/// ASF lists rotations in the order they apply: "XYZ" with angles (a, b, c) is Rz(c)·Ry(b)·Rx(a).
Eigen::Matrix3d asf_rotation(const std::array<double, 3>& angles_rad, const std::string& order) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char axis : order)
    r = elementary(axis, angles_rad[static_cast<std::size_t>(axis - 'x')]) * r;
  return r;
}

bool is_rotation(Channel c) {
  return c == Channel::Xrotation || c == Channel::Yrotation || c == Channel::Zrotation;
}

/// The permutation that reverses the rotation channels among themselves, leaving translations in
/// place: dof order → shared channel order, and (being an involution) back. perm[i] is the slot
/// the i-th listed channel moves to.
std::vector<int> rotation_reversal(const std::vector<Channel>& listed) {
  std::vector<int> rotation_slots;
  for (std::size_t i = 0; i < listed.size(); ++i) {
    if (is_rotation(listed[i])) rotation_slots.push_back(static_cast<int>(i));
  }
  std::vector<int> perm(listed.size());
  for (std::size_t i = 0; i < listed.size(); ++i) perm[i] = static_cast<int>(i);
  for (std::size_t k = 0; k < rotation_slots.size(); ++k) {
    perm[static_cast<std::size_t>(rotation_slots[k])] =
        rotation_slots[rotation_slots.size() - 1 - k];
  }
  return perm;
}

std::optional<Channel> channel_from_dof(std::string_view token) {
  const std::string t = lower(token);
  if (t == "tx") return Channel::Xposition;
  if (t == "ty") return Channel::Yposition;
  if (t == "tz") return Channel::Zposition;
  if (t == "rx") return Channel::Xrotation;
  if (t == "ry") return Channel::Yrotation;
  if (t == "rz") return Channel::Zrotation;
  return std::nullopt;
}

/// Parses a dof / order list (tokens from index `first`) into shared-order channels.
std::vector<Channel> parse_dofs(const std::vector<std::string_view>& tokens, std::size_t first,
                                const std::string& source, std::int64_t line) {
  std::vector<Channel> listed;
  for (std::size_t i = first; i < tokens.size(); ++i) {
    if (lower(tokens[i]) == "l") {
      fail(source, line, "the length dof 'l' is not supported (expected tx ty tz rx ry rz)");
    }
    const auto c = channel_from_dof(tokens[i]);
    if (!c)
      fail(source, line, fmt::format("expected a dof (tx ty tz rx ry rz), found '{}'", tokens[i]));
    if (std::find(listed.begin(), listed.end(), *c) != listed.end()) {
      fail(source, line, fmt::format("dof '{}' listed twice", tokens[i]));
    }
    listed.push_back(*c);
  }
  const auto perm = rotation_reversal(listed);
  std::vector<Channel> channels(listed.size());
  for (std::size_t i = 0; i < listed.size(); ++i)
    channels[static_cast<std::size_t>(perm[i])] = listed[i];
  return channels;
}

/// An axis order token such as "XYZ": a permutation of x, y, z.
std::string parse_order(std::string_view token, const std::string& source, std::int64_t line) {
  std::string order = lower(token);
  std::string sorted = order;
  std::sort(sorted.begin(), sorted.end());
  if (sorted != "xyz")
    fail(source, line, fmt::format("expected an axis order such as XYZ, found '{}'", token));
  return order;
}

struct AsfBone {
  std::string name;
  std::int64_t line = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0.0;
  std::optional<Eigen::Matrix3d> axis;
  std::vector<Channel> channels;
  std::int64_t limits_line = 0;
  std::size_t limit_values = 0;
};

struct AsfRoot {
  bool seen = false;
  std::vector<Channel> channels;
  std::string axis_order = "xyz";
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<double, 3> orientation{0.0, 0.0, 0.0};
};

/// The state of one ASF parse; each section has its own method.
class AsfParser {
 public:
  AsfParser(std::string_view text, const std::string& source, const ReadOptions& options,
            std::vector<std::string>& warnings)
      : reader_(text), source_(source), options_(options), warnings_(warnings) {}

  Skeleton parse(double* mm_per_unit_out) {
    std::vector<std::string_view> t;
    bool any_section = false;
    while (reader_.next(t)) {
      if (t[0][0] != ':')
        fail(source_, reader_.line(),
             fmt::format("expected a ':section' keyword, found '{}'", t[0]));
      any_section = true;
      const std::string section = lower(t[0]);
      if (section == ":version" || section == ":name") continue;
      if (section == ":units") {
        parse_units();
      } else if (section == ":documentation") {
        skip_section();
      } else if (section == ":root") {
        parse_root();
      } else if (section == ":bonedata") {
        parse_bonedata();
      } else if (section == ":hierarchy") {
        parse_hierarchy();
      } else {
        warnings_.push_back(
            fmt::format("{}:{}: unknown section '{}' skipped", source_, reader_.line(), t[0]));
        skip_section();
      }
    }
    if (!any_section)
      fail(source_, std::max<std::int64_t>(reader_.line(), 1),
           "expected an ASF file (':version', ':units', ':root', …), found no sections");
    if (!root_.seen) fail(source_, reader_.line(), "expected a :root section");
    if (!hierarchy_seen_) fail(source_, reader_.line(), "expected a :hierarchy section");
    Skeleton skeleton = build();
    if (mm_per_unit_out) *mm_per_unit_out = resolve_unit();
    return skeleton;
  }

 private:
  /// Skips lines up to the next ':section' line.
  void skip_section() {
    std::vector<std::string_view> t;
    while (reader_.next(t)) {
      if (t[0][0] == ':') {
        reader_.unread();
        return;
      }
    }
  }

  void parse_units() {
    std::vector<std::string_view> t;
    while (reader_.next(t)) {
      if (t[0][0] == ':') {
        reader_.unread();
        return;
      }
      const std::string key = lower(t[0]);
      const auto line = reader_.line();
      if (key == "length" || key == "mass") {
        const double v = number_at(t, 1, source_, line, key.c_str());
        if (!(v > 0.0))
          fail(source_, line, fmt::format("expected a positive {} unit, found {}", key, v));
        if (key == "length") length_unit_ = v;
      } else if (key == "angle") {
        const std::string a = t.size() > 1 ? lower(t[1]) : "";
        if (a == "deg" || a == "degree" || a == "degrees") {
          radians_per_angle_unit_ = 1.0 / kDegPerRad;
        } else if (a == "rad" || a == "radian" || a == "radians") {
          radians_per_angle_unit_ = 1.0;
        } else {
          fail(source_, line,
               fmt::format("expected angle deg or rad, found '{}'", t.size() > 1 ? t[1] : ""));
        }
      } else {
        warnings_.push_back(fmt::format("{}:{}: unknown unit '{}' ignored", source_, line, t[0]));
      }
    }
  }

  std::array<double, 3> three_numbers(const std::vector<std::string_view>& t, const char* what) {
    if (t.size() < 4)
      fail(source_, reader_.line(), fmt::format("expected 3 numbers after '{}'", what));
    return {number_at(t, 1, source_, reader_.line(), what),
            number_at(t, 2, source_, reader_.line(), what),
            number_at(t, 3, source_, reader_.line(), what)};
  }

  void parse_root() {
    if (root_.seen) fail(source_, reader_.line(), "expected one :root section, found a second");
    root_.seen = true;
    std::vector<std::string_view> t;
    while (reader_.next(t)) {
      if (t[0][0] == ':') {
        reader_.unread();
        return;
      }
      const std::string key = lower(t[0]);
      if (key == "order") {
        root_.channels = parse_dofs(t, 1, source_, reader_.line());
      } else if (key == "axis") {
        if (t.size() < 2) fail(source_, reader_.line(), "expected an axis order after 'axis'");
        root_.axis_order = parse_order(t[1], source_, reader_.line());
      } else if (key == "position") {
        const auto p = three_numbers(t, "position");
        root_.position = Eigen::Vector3d(p[0], p[1], p[2]);
      } else if (key == "orientation") {
        root_.orientation = three_numbers(t, "orientation");
      } else {
        warnings_.push_back(
            fmt::format("{}:{}: unknown root key '{}' ignored", source_, reader_.line(), t[0]));
      }
    }
  }

  void parse_bonedata() {
    std::vector<std::string_view> t;
    while (reader_.next(t)) {
      if (t[0][0] == ':') {
        reader_.unread();
        return;
      }
      if (lower(t[0]) != "begin")
        fail(source_, reader_.line(), fmt::format("expected 'begin' of a bone, found '{}'", t[0]));
      parse_bone();
    }
  }

  void parse_bone() {
    AsfBone bone;
    bone.line = reader_.line();
    bool has_direction = false, has_length = false;
    std::vector<std::string_view> t;
    while (true) {
      if (!reader_.next(t))
        fail(source_, reader_.line(),
             fmt::format("expected 'end' of the bone begun at line {}, found the end of the file",
                         bone.line));
      const std::string key = lower(t[0]);
      const auto line = reader_.line();
      if (key == "end") break;
      if (t[0][0] == ':' || key == "begin")
        fail(source_, line,
             fmt::format("expected 'end' of the bone begun at line {}, found '{}'", bone.line,
                         t[0]));
      if (key == "id" || key == "bodymass" || key == "cofmass") {
        number_at(t, 1, source_, line, key.c_str());
      } else if (key == "name") {
        if (t.size() != 2) fail(source_, line, "expected one bone name after 'name'");
        bone.name = std::string(t[1]);
      } else if (key == "direction") {
        const auto d = three_numbers(t, "direction");
        bone.direction = Eigen::Vector3d(d[0], d[1], d[2]);
        has_direction = true;
      } else if (key == "length") {
        bone.length = number_at(t, 1, source_, line, "length");
        if (bone.length < 0.0)
          fail(source_, line, fmt::format("expected a length >= 0, found {}", bone.length));
        has_length = true;
      } else if (key == "axis") {
        const auto a = three_numbers(t, "axis");
        if (t.size() < 5)
          fail(source_, line, "expected an axis order (e.g. XYZ) after the 3 axis angles");
        const std::string order = parse_order(t[4], source_, line);
        bone.axis = asf_rotation({a[0] * radians_per_angle_unit_, a[1] * radians_per_angle_unit_,
                                  a[2] * radians_per_angle_unit_},
                                 order);
      } else if (key == "dof") {
        bone.channels = parse_dofs(t, 1, source_, line);
      } else if (key == "limits") {
        bone.limits_line = line;
        count_limits(t, 1, bone);
      } else if (t[0][0] == '(' && bone.limits_line > 0) {
        count_limits(t, 0, bone);
      } else {
        warnings_.push_back(
            fmt::format("{}:{}: unknown bone key '{}' ignored", source_, line, t[0]));
      }
    }
    if (bone.name.empty()) fail(source_, bone.line, "expected a 'name' in this bone");
    if (!has_direction || !has_length)
      fail(source_, bone.line,
           fmt::format("expected 'direction' and 'length' in bone '{}'", bone.name));
    const double norm = bone.direction.norm();
    if (norm == 0.0 && bone.length > 0.0)
      fail(source_, bone.line,
           fmt::format("expected a non-zero direction in bone '{}'", bone.name));
    // ASF's direction is a unit vector; files print it rounded, so renormalise.
    if (norm > 0.0) bone.direction /= norm;
    if (bone.limits_line > 0 && bone.limit_values != 2 * bone.channels.size()) {
      fail(source_, bone.limits_line,
           fmt::format("expected {} limit pairs (one per dof) in bone '{}', found {} values",
                       bone.channels.size(), bone.name, bone.limit_values));
    }
    if (bone.name == "root" || bone_index_.count(bone.name)) {
      fail(source_, bone.line, fmt::format("bone name '{}' used twice", bone.name));
    }
    bone_index_[bone.name] = bones_.size();
    bones_.push_back(std::move(bone));
  }

  /// Limits are "(min max)" pairs, possibly one per line, with inf allowed.
  void count_limits(const std::vector<std::string_view>& t, std::size_t first, AsfBone& bone) {
    for (std::size_t i = first; i < t.size(); ++i) {
      std::string_view tok = t[i];
      while (!tok.empty() && tok.front() == '(') tok.remove_prefix(1);
      while (!tok.empty() && tok.back() == ')') tok.remove_suffix(1);
      if (tok.empty()) continue;
      if (!to_number(tok, true))
        fail(source_, reader_.line(), fmt::format("expected a limit value, found '{}'", t[i]));
      ++bone.limit_values;
    }
  }

  void parse_hierarchy() {
    hierarchy_seen_ = true;
    std::vector<std::string_view> t;
    if (!reader_.next(t) || lower(t[0]) != "begin")
      fail(source_, reader_.line(), "expected 'begin' after :hierarchy");
    while (true) {
      if (!reader_.next(t))
        fail(source_, reader_.line(), "expected 'end' of :hierarchy, found the end of the file");
      if (lower(t[0]) == "end") return;
      const std::string parent(t[0]);
      if (parent != "root" && !bone_index_.count(parent))
        fail(source_, reader_.line(), fmt::format("unknown bone '{}' in :hierarchy", parent));
      for (std::size_t i = 1; i < t.size(); ++i) {
        const std::string child(t[i]);
        if (!bone_index_.count(child))
          fail(source_, reader_.line(), fmt::format("unknown bone '{}' in :hierarchy", child));
        if (parent_of_.count(child))
          fail(source_, reader_.line(), fmt::format("bone '{}' given a second parent", child));
        parent_of_[child] = parent;
        children_[parent].push_back(child);
      }
    }
  }

  Skeleton build() {
    Skeleton skeleton;
    Joint root;
    root.name = "root";
    root.offset = root_.position;
    root.channels = root_.channels;
    root.axis = asf_rotation({root_.orientation[0] * radians_per_angle_unit_,
                              root_.orientation[1] * radians_per_angle_unit_,
                              root_.orientation[2] * radians_per_angle_unit_},
                             root_.axis_order);
    skeleton.joints.push_back(root);
    // Depth-first, children in the order :hierarchy lists them; explicit stack so a deep
    // (hostile) chain cannot overflow the call stack.
    struct Pending {
      std::string bone;
      int parent_joint;
      Eigen::Vector3d offset;
    };
    std::vector<Pending> stack;
    auto push_children = [&](const std::string& parent, int parent_joint,
                             const Eigen::Vector3d& offset) {
      const auto it = children_.find(parent);
      if (it == children_.end()) return;
      for (auto c = it->second.rbegin(); c != it->second.rend(); ++c)
        stack.push_back({*c, parent_joint, offset});
    };
    push_children("root", 0, Eigen::Vector3d::Zero());
    while (!stack.empty()) {
      Pending p = std::move(stack.back());
      stack.pop_back();
      const AsfBone& bone = bones_[bone_index_.at(p.bone)];
      Joint joint;
      joint.name = bone.name;
      joint.parent = p.parent_joint;
      joint.offset = p.offset;
      joint.channels = bone.channels;
      if (bone.axis) joint.axis = *bone.axis;
      const int index = static_cast<int>(skeleton.joints.size());
      skeleton.joints.push_back(std::move(joint));
      const Eigen::Vector3d bone_vector = bone.direction * bone.length;
      if (children_.count(bone.name)) {
        push_children(bone.name, index, bone_vector);
      } else {
        Joint end;
        end.name = bone.name + "_End";
        end.parent = index;
        end.offset = bone_vector;
        end.end_site = true;
        skeleton.joints.push_back(std::move(end));
      }
    }
    for (const auto& bone : bones_) {
      if (!parent_of_.count(bone.name))
        fail(source_, bone.line, fmt::format("bone '{}' is not in the :hierarchy", bone.name));
    }
    // Every bone has one parent and all hang from the root, so a cycle shows as a bone never
    // reached from the root.
    if (skeleton.joints.size() < bones_.size() + 1)
      fail(source_, reader_.line(),
           "the :hierarchy has a cycle (some bones are not reached from the root)");
    std::set<std::string> names;
    for (const auto& j : skeleton.joints) {
      if (!names.insert(j.name).second)
        fail(source_, reader_.line(),
             fmt::format("joint name '{}' occurs twice (a bone named like an End Site)", j.name));
    }
    return skeleton;
  }

  double resolve_unit() {
    if (length_unit_) return kMmPerInch / *length_unit_;
    if (options_.mm_per_unit) return *options_.mm_per_unit;
    warnings_.push_back(fmt::format(
        "{}: no ':units length'; assuming the Acclaim default (1 unit = 1 inch = 25.4 mm)",
        source_));
    return kMmPerInch;
  }

  LineReader reader_;
  const std::string& source_;
  const ReadOptions& options_;
  std::vector<std::string>& warnings_;
  std::optional<double> length_unit_;
  double radians_per_angle_unit_ = 1.0 / kDegPerRad;
  AsfRoot root_;
  std::vector<AsfBone> bones_;
  std::map<std::string, std::size_t> bone_index_;
  std::map<std::string, std::string> parent_of_;
  std::map<std::string, std::vector<std::string>> children_;
  bool hierarchy_seen_ = false;
};

/// The state of one AMC parse against its skeleton: keyword lines, frame-number lines and bone
/// lines each have their own method, like AsfParser's sections.
class AmcParser {
 public:
  AmcParser(std::string_view text, const std::string& source, const Skeleton& skeleton,
            const ReadOptions& options, std::vector<std::string>& warnings)
      : reader_(text),
        source_(source),
        skeleton_(skeleton),
        options_(options),
        warnings_(warnings) {
    for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
      const Joint& joint = skeleton.joints[j];
      if (!joint.channels.empty()) {
        target_of_[joint.name] = targets_.size();
        targets_.push_back({static_cast<int>(j), columns_, rotation_reversal(joint.channels)});
      }
      columns_ += static_cast<int>(joint.channels.size());
    }
    seen_.assign(targets_.size(), 0);
  }

  SkeletalMotion parse(double mm_per_unit) {
    std::vector<std::string_view> t;
    while (reader_.next(t)) {
      if (t[0][0] == ':') {
        parse_keyword(t);
      } else if (t.size() == 1 && std::all_of(t[0].begin(), t[0].end(),
                                              [](char c) { return c >= '0' && c <= '9'; })) {
        parse_frame_number(t[0]);
      } else {
        parse_bone_line(t);
      }
    }
    finish_frame();
    if (frames_ == 0)
      fail(source_, std::max<std::int64_t>(reader_.line(), 1),
           "expected at least one frame (a frame number line), found none");
    report_absent_bones();
    warnings_.push_back(fmt::format("{}: AMC files hold no frame rate; assuming {} fps (CMU)",
                                    source_, kAmcDefaultFps));
    SkeletalMotion motion;
    motion.skeleton = skeleton_;
    motion.fps = kAmcDefaultFps;
    motion.mm_per_unit = mm_per_unit;
    motion.channel_values =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            values_.data(), frames_, columns_);
    return motion;
  }

 private:
  /// Where one joint's AMC values go in a frame row.
  struct Target {
    int joint;
    int first_column;
    std::vector<int> perm;  // AMC value k → column first_column + perm[k]
  };

  void parse_keyword(const std::vector<std::string_view>& t) {
    const std::int64_t line = reader_.line();
    if (frames_ > 0)
      fail(source_, line, fmt::format("expected a bone line or frame number, found '{}'", t[0]));
    const std::string key = lower(t[0]);
    if (key == ":fully-specified") {
      fully_specified_ = true;
    } else if (key == ":degrees") {
      degrees_per_value_ = 1.0;
    } else if (key == ":radians") {
      degrees_per_value_ = kDegPerRad;
    } else {
      warnings_.push_back(fmt::format("{}:{}: unknown keyword '{}' ignored", source_, line, t[0]));
    }
  }

  void parse_frame_number(std::string_view token) {
    const std::int64_t line = reader_.line();
    const std::optional<std::int64_t> parsed = text_table::parse_integer(token);
    if (!parsed) fail(source_, line, fmt::format("expected a frame number, found '{}'", token));
    if (frames_ > 0 && *parsed != last_frame_number_ + 1) {
      fail(source_, line,
           fmt::format("expected frame number {}, found {}", last_frame_number_ + 1, *parsed));
    }
    finish_frame();
    ++frames_;
    last_frame_number_ = *parsed;
    frame_line_ = line;
    values_.resize(values_.size() + static_cast<std::size_t>(columns_), 0.0);
    std::fill(seen_.begin(), seen_.end(), 0);
  }

  void parse_bone_line(const std::vector<std::string_view>& t) {
    const std::int64_t line = reader_.line();
    if (frames_ == 0)
      fail(source_, line,
           fmt::format("expected a frame number before the first bone line, found '{}'", t[0]));
    const auto it = target_of_.find(t[0]);
    if (it == target_of_.end()) {
      fail(source_, line,
           fmt::format("expected a bone of the skeleton that has dofs, found '{}'", t[0]));
    }
    const std::size_t k = it->second;
    if (seen_[k])
      fail(source_, line,
           fmt::format("bone '{}' given twice in frame {}", t[0], last_frame_number_));
    seen_[k] = 1;
    const Target& target = targets_[k];
    const Joint& joint = skeleton_.joints[static_cast<std::size_t>(target.joint)];
    if (t.size() - 1 != joint.channels.size()) {
      fail(source_, line,
           fmt::format("expected {} values for bone '{}', found {}", joint.channels.size(), t[0],
                       t.size() - 1));
    }
    double* row =
        values_.data() + static_cast<std::size_t>(frames_ - 1) * static_cast<std::size_t>(columns_);
    for (std::size_t v = 0; v < target.perm.size(); ++v) {
      const auto slot = static_cast<std::size_t>(target.perm[v]);
      double value = number_at(t, v + 1, source_, line, "a dof value");
      if (is_rotation(joint.channels[slot])) value *= degrees_per_value_;
      row[static_cast<std::size_t>(target.first_column) + slot] = value;
    }
  }

  /// Counts the bones the frame just read left out.
  void finish_frame() {
    if (frames_ == 0) return;
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      if (seen_[k]) continue;
      if (absent_++ == 0) {
        first_absent_ = fmt::format(
            "bone '{}' absent from frame {}",
            skeleton_.joints[static_cast<std::size_t>(targets_[k].joint)].name, last_frame_number_);
        first_absent_line_ = frame_line_;
      }
    }
  }

  void report_absent_bones() {
    if (absent_ == 0) return;
    const std::string what = fmt::format("{} bone-frames absent (first: {}), set to the rest pose",
                                         absent_, first_absent_);
    if (fully_specified_ && !options_.lenient) {
      fail(source_, first_absent_line_, fmt::format("the file says :FULLY-SPECIFIED but {}", what),
           true);
    }
    warnings_.push_back(fmt::format("{}: {}", source_, what));
  }

  LineReader reader_;
  const std::string& source_;
  const Skeleton& skeleton_;
  const ReadOptions& options_;
  std::vector<std::string>& warnings_;
  std::map<std::string, std::size_t, std::less<>> target_of_;
  std::vector<Target> targets_;
  int columns_ = 0;
  bool fully_specified_ = false;
  double degrees_per_value_ = 1.0;
  std::vector<double> values_;  // frames × columns, row-major
  std::int64_t frames_ = 0;
  std::int64_t last_frame_number_ = 0;
  std::int64_t frame_line_ = 0;
  std::vector<char> seen_;
  std::int64_t absent_ = 0;
  std::string first_absent_;
  std::int64_t first_absent_line_ = 0;
};

}  // namespace

Skeleton parse_asf(std::string_view text, const std::string& source_name,
                   const ReadOptions& options, std::vector<std::string>& warnings,
                   double* mm_per_unit_out) {
  return AsfParser(text, source_name, options, warnings).parse(mm_per_unit_out);
}

Skeleton read_asf(const std::filesystem::path& asf, const ReadOptions& options,
                  std::vector<std::string>& warnings, double* mm_per_unit_out) {
  return parse_asf(text_table::read_file(asf), asf.string(), options, warnings, mm_per_unit_out);
}

SkeletalMotion parse_amc(std::string_view text, const std::string& source_name,
                         const Skeleton& skeleton, double mm_per_unit, const ReadOptions& options,
                         std::vector<std::string>& warnings) {
  return AmcParser(text, source_name, skeleton, options, warnings).parse(mm_per_unit);
}

std::filesystem::path default_asf_for(const std::filesystem::path& amc) {
  const std::string stem = amc.stem().string();
  const std::string subject = stem.substr(0, stem.find('_'));
  return amc.parent_path() / (subject + ".asf");
}

SkeletalMotion read_amc(const std::filesystem::path& amc, const ReadOptions& options,
                        std::vector<std::string>& warnings) {
  const std::filesystem::path asf = options.skeleton ? *options.skeleton : default_asf_for(amc);
  if (!std::filesystem::exists(asf)) {
    throw ParseError(
        amc.string(), FileLocation{},
        fmt::format(
            "needs its skeleton, but {} does not exist ({}; give one with --skeleton FILE.asf)",
            asf.string(), options.skeleton ? "as given" : "the subject's .asf beside the AMC"));
  }
  const std::string amc_text = text_table::read_file(amc);
  double mm_per_unit = 1.0;
  const Skeleton skeleton = read_asf(asf, options, warnings, &mm_per_unit);
  return parse_amc(amc_text, amc.string(), skeleton, mm_per_unit, options, warnings);
}

}  // namespace duet
