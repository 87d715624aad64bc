#include "duet/io/bvh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <system_error>

#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"
#include "duet/io/text_table.hpp"

namespace duet {
namespace {

// Larger frame counts are not a recording but a corrupted header; rejected before anything is
// sized from them.
constexpr std::int64_t kMaxFrames = 100'000'000;
// Indentation stops growing here so that a pathologically deep hierarchy cannot make the
// written file quadratic in its depth.
constexpr std::size_t kMaxIndent = 64;

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

// A line break is "\n", "\r\n" or a lone "\r" (old Mac files).
bool ends_line(std::string_view text, std::size_t i) {
  return text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'));
}

std::string quoted(std::string_view token) {
  constexpr std::size_t kShown = 40;
  if (token.size() > kShown) return fmt::format("'{}…'", token.substr(0, kShown));
  return fmt::format("'{}'", token);
}

struct Token {
  std::string_view text;
  std::int64_t line = 0;
};

// Splits the hierarchy into white-space separated tokens, counting lines.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  std::optional<Token> next() {
    skip_space();
    if (pos_ == text_.size()) return std::nullopt;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return Token{text_.substr(start, pos_ - start), line_};
  }
  /// Moves past the end of the current line; returns the non-space text left on it.
  std::string_view rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !ends_line(text_, pos_)) ++pos_;
    std::string_view rest = text_.substr(start, pos_ - start);
    while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
    if (pos_ < text_.size()) {
      if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
      ++pos_;
      ++line_;
    }
    return rest;
  }
  std::int64_t line() const { return line_; }
  std::size_t position() const { return pos_; }

 private:
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (ends_line(text_, pos_)) ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1;
};

using text_table::NumberStatus;
using text_table::parse_integer;

std::optional<Channel> parse_channel(std::string_view token) {
  static constexpr std::array<std::pair<std::string_view, Channel>, 6> kNames{{
      {"Xposition", Channel::Xposition},
      {"Yposition", Channel::Yposition},
      {"Zposition", Channel::Zposition},
      {"Xrotation", Channel::Xrotation},
      {"Yrotation", Channel::Yrotation},
      {"Zrotation", Channel::Zrotation},
  }};
  for (const auto& [name, channel] : kNames) {
    if (token == name) return channel;
  }
  return std::nullopt;
}

// The spacing between frame times the written digits can express: ".0083333" → 1e-7.
double printed_resolution(std::string_view token) {
  int exponent = 0;
  const std::size_t e = token.find_first_of("eE");
  if (e != std::string_view::npos) {
    exponent = static_cast<int>(parse_integer(token.substr(e + 1)).value_or(0));
    token = token.substr(0, e);
  }
  const std::size_t dot = token.find('.');
  const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(token.size() - dot - 1);
  return std::pow(10.0, exponent - decimals);
}

// The rate is the integer one when the frame time is that rate's reciprocal rounded to the
// printed digits, as exporters write 1/120 s; otherwise exactly 1 / frame time.
double fps_from_frame_time(double frame_time, std::string_view token) {
  const double fps = 1.0 / frame_time;
  if (!(fps >= 0.5 && fps < 1e6)) return fps;
  const double rounded = std::round(fps);
  const double slack = 0.5 * printed_resolution(token) * (1.0 + 1e-9);
  return std::abs(1.0 / rounded - frame_time) <= slack ? rounded : fps;
}

struct OpenJoint {
  int index = 0;
  bool saw_offset = false;
  bool saw_channels = false;
  bool has_end_site = false;
  std::int64_t line = 0;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& source, const ReadOptions& options,
            std::vector<std::string>& warnings)
      : text_(text), source_(source), options_(options), warnings_(warnings), lexer_(text) {}

  SkeletalMotion parse() {
    SkeletalMotion motion;
    parse_hierarchy(motion.skeleton);
    parse_motion(motion);
    const Skeleton sizing = read_absolute_translations(motion);
    motion.mm_per_unit = choose_unit(sizing);
    return motion;
  }

 private:
  [[noreturn]] void fail(std::int64_t line, const std::string& expected,
                         bool lenient_could_read = false) const {
    throw ParseError(source_, FileLocation{line, std::nullopt}, expected, lenient_could_read);
  }

  Token next(std::string_view what) {
    auto token = lexer_.next();
    if (!token) fail(lexer_.line(), fmt::format("expected {}, but the file ends here", what));
    return *token;
  }
  void expect(std::string_view keyword, std::string_view context) {
    const Token token = next(fmt::format("'{}' {}", keyword, context));
    if (token.text != keyword) {
      fail(token.line,
           fmt::format("expected '{}' {}, got {}", keyword, context, quoted(token.text)));
    }
  }
  double number(std::string_view what) {
    const Token token = next(what);
    double value = 0.0;
    switch (text_table::parse_number(token.text, value)) {
      case NumberStatus::kOk:
        return value;
      case NumberStatus::kNotANumber:
        fail(token.line, fmt::format("expected {} (a number), got {}", what, quoted(token.text)));
      case NumberStatus::kNotFinite:
        fail(token.line,
             fmt::format("expected {} (a finite number), got {}", what, quoted(token.text)));
    }
    fail(token.line, "unreachable");
  }

  int add_joint(Skeleton& skeleton, std::string name, int parent, bool end_site,
                std::int64_t line) {
    for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
      if (skeleton.joints[j].name == name) {
        fail(line, fmt::format("expected a unique joint name, but '{}' is already used at line {}",
                               name, joint_lines_[j]));
      }
    }
    Joint joint;
    joint.name = std::move(name);
    joint.parent = parent;
    joint.end_site = end_site;
    skeleton.joints.push_back(std::move(joint));
    joint_lines_.push_back(line);
    return static_cast<int>(skeleton.joints.size()) - 1;
  }

  std::string joint_name(std::string_view keyword) {
    const Token token = next(fmt::format("a joint name after {}", keyword));
    if (token.text == "{" || token.text == "}") {
      fail(token.line,
           fmt::format("expected a joint name after {}, got {}", keyword, quoted(token.text)));
    }
    return std::string(token.text);
  }

  void parse_offset(Joint& joint, OpenJoint& open, std::int64_t line) {
    if (open.saw_offset) fail(line, fmt::format("expected one OFFSET in joint '{}'", joint.name));
    open.saw_offset = true;
    for (int axis = 0; axis < 3; ++axis) {
      joint.offset[axis] =
          number(fmt::format("the {} OFFSET of joint '{}'", "xyz"[axis], joint.name));
    }
  }

  void parse_channels(Joint& joint, OpenJoint& open, std::int64_t line) {
    if (open.saw_channels) {
      fail(line, fmt::format("expected one CHANNELS line in joint '{}'", joint.name));
    }
    open.saw_channels = true;
    const Token count_token = next("a channel count");
    const auto count = parse_integer(count_token.text);
    const bool allowed = count && (joint.end_site ? *count == 0 : (*count == 3 || *count == 6));
    if (!allowed) {
      fail(count_token.line, fmt::format("expected {} for joint '{}', got {}",
                                         joint.end_site ? "0 channels" : "3 or 6 channels",
                                         joint.name, quoted(count_token.text)));
    }
    for (std::int64_t k = 0; k < *count; ++k) {
      const Token token = next(fmt::format("channel {} of joint '{}'", k + 1, joint.name));
      const auto channel = parse_channel(token.text);
      if (!channel) {
        fail(token.line, fmt::format("expected a channel name (Xposition … Zrotation) for "
                                     "joint '{}', got {}",
                                     joint.name, quoted(token.text)));
      }
      for (Channel seen : joint.channels) {
        if (seen == *channel) {
          fail(token.line, fmt::format("expected each channel once in joint '{}', but {} repeats",
                                       joint.name, channel_name(*channel)));
        }
      }
      joint.channels.push_back(*channel);
    }
  }

  void close_joint(const Skeleton& skeleton, const OpenJoint& open, std::int64_t line) {
    const Joint& joint = skeleton.joints[static_cast<std::size_t>(open.index)];
    if (!open.saw_offset) fail(line, fmt::format("expected an OFFSET in joint '{}'", joint.name));
    if (!joint.end_site && !open.saw_channels) {
      fail(line, fmt::format("expected a CHANNELS line in joint '{}'", joint.name));
    }
  }

  void parse_hierarchy(Skeleton& skeleton) {
    expect("HIERARCHY", "at the start of a BVH file");
    const Token root = next("ROOT");
    if (root.text != "ROOT")
      fail(root.line, fmt::format("expected ROOT, got {}", quoted(root.text)));
    const std::int64_t root_line = root.line;
    std::string root_name = joint_name("ROOT");
    std::vector<OpenJoint> open;
    open.push_back({add_joint(skeleton, std::move(root_name), -1, false, root_line), false, false,
                    false, root_line});
    expect("{", fmt::format("opening joint '{}'", skeleton.joints.back().name));

    // Iterative rather than recursive so that a deeply nested (hostile) file cannot exhaust
    // the stack.
    while (!open.empty()) {
      OpenJoint& current = open.back();
      const std::string context =
          fmt::format("OFFSET, CHANNELS, JOINT, End Site or '}}' in joint '{}'",
                      skeleton.joints[static_cast<std::size_t>(current.index)].name);
      const Token token = next(context);
      Joint& joint = skeleton.joints[static_cast<std::size_t>(current.index)];
      if (token.text == "OFFSET") {
        parse_offset(joint, current, token.line);
      } else if (token.text == "CHANNELS") {
        parse_channels(joint, current, token.line);
      } else if (token.text == "JOINT" || token.text == "End") {
        const bool end_site = token.text == "End";
        if (joint.end_site) {
          fail(token.line, fmt::format("expected '}}' closing the End Site of '{}', got {}",
                                       skeleton.joints[static_cast<std::size_t>(joint.parent)].name,
                                       quoted(token.text)));
        }
        close_joint(skeleton, current, token.line);  // OFFSET and CHANNELS come before children
        std::string name;
        if (end_site) {
          const Token site = next("'Site' after 'End'");
          if (site.text != "Site" && site.text != "site") {
            fail(site.line, fmt::format("expected 'Site' after 'End', got {}", quoted(site.text)));
          }
          if (current.has_end_site) {
            fail(token.line,
                 fmt::format("expected at most one End Site in joint '{}'", joint.name));
          }
          current.has_end_site = true;
          name = joint.name + "_End";
        } else {
          name = joint_name("JOINT");
        }
        const int parent = current.index;
        const int index = add_joint(skeleton, std::move(name), parent, end_site, token.line);
        open.push_back({index, false, false, false, token.line});
        expect("{", fmt::format("opening joint '{}'", skeleton.joints.back().name));
      } else if (token.text == "}") {
        close_joint(skeleton, current, token.line);
        open.pop_back();
      } else {
        fail(token.line, fmt::format("expected {}, got {}", context, quoted(token.text)));
      }
    }
  }

  void parse_motion(SkeletalMotion& motion) {
    const Token keyword = next("MOTION after the hierarchy");
    if (keyword.text != "MOTION") {
      fail(keyword.line, fmt::format("expected MOTION after the hierarchy (one ROOT only), got {}",
                                     quoted(keyword.text)));
    }
    expect_label({"Frames:"}, "'Frames:'");
    const Token frames_token = next("the number of frames");
    const auto header_frames = parse_integer(frames_token.text);
    if (!header_frames || *header_frames < 0 || *header_frames > kMaxFrames) {
      fail(frames_token.line, fmt::format("expected a frame count from 0 to {}, got {}", kMaxFrames,
                                          quoted(frames_token.text)));
    }
    expect_label({"Frame", "Time:"}, "'Frame Time:'");
    const Token time_token = next("the frame time");
    double frame_time = 0.0;
    const NumberStatus status = text_table::parse_number(time_token.text, frame_time);
    if (status != NumberStatus::kOk || !(frame_time > 0.0) || !std::isfinite(1.0 / frame_time)) {
      fail(time_token.line, fmt::format("expected a positive frame time in seconds, got {}",
                                        quoted(time_token.text)));
    }
    motion.fps = fps_from_frame_time(frame_time, time_token.text);
    if (const std::string_view rest = lexer_.rest_of_line(); !rest.empty()) {
      fail(time_token.line,
           fmt::format("expected the end of the line after the frame time, got {}", quoted(rest)));
    }
    read_frames(motion, *header_frames, lexer_.position(), lexer_.line());
  }

  // Accepts a label written as one token ("Frames:") or split ("Frame" "Time:", "Frames" ":").
  void expect_label(std::initializer_list<std::string_view> words, std::string_view label) {
    for (std::size_t w = 0; w < words.size(); ++w) {
      const std::string_view word = *(words.begin() + w);
      const bool last = w + 1 == words.size();
      const Token token = next(label);
      if (last && token.text.size() + 1 == word.size() &&
          word.substr(0, token.text.size()) == token.text) {
        expect(":", fmt::format("after {}", quoted(token.text)));
        continue;
      }
      if (token.text != word) {
        fail(token.line, fmt::format("expected {}, got {}", label, quoted(token.text)));
      }
    }
  }

  void read_frames(SkeletalMotion& motion, std::int64_t header_frames, std::size_t start,
                   std::int64_t first_line) {
    const auto channels = static_cast<std::size_t>(motion.skeleton.channel_count());
    std::size_t content_end = text_.size();
    while (content_end > start && is_space(text_[content_end - 1])) --content_end;

    std::vector<double> values;
    // Sized from the bytes present, never from the header alone: a value takes two bytes.
    values.reserve(std::min<std::size_t>(static_cast<std::size_t>(header_frames) * channels,
                                         (content_end - start) / 2 + 1));
    std::vector<std::string_view> tokens;
    tokens.reserve(channels + 1);

    std::int64_t frames_read = 0;
    std::int64_t extra_lines = 0;
    std::int64_t first_extra_line = 0;
    std::optional<std::int64_t> cut_line;
    std::size_t cut_values = 0;
    std::int64_t line = first_line;
    std::int64_t last_data_line = first_line - 1;  // the frame-time line until data is seen
    std::size_t pos = start;
    while (pos < content_end) {
      std::size_t end = pos;
      while (end < text_.size() && !ends_line(text_, end)) ++end;
      const bool last_line = end >= content_end;
      split_line(text_.substr(pos, end - pos), tokens, channels);
      if (!tokens.empty()) {
        last_data_line = line;
        if (frames_read == header_frames) {
          // Ignored by --lenient, but a NaN or garbage anywhere still makes the file unreadable.
          if (extra_lines++ == 0) first_extra_line = line;
          split_line(text_.substr(pos, end - pos), tokens, std::numeric_limits<std::size_t>::max());
          for (std::string_view token : tokens) frame_value(token, line);
        } else if (tokens.size() > channels) {
          fail(line, fmt::format("expected {} values in frame {}, found more", channels,
                                 frames_read + 1));
        } else if (tokens.size() < channels && !last_line) {
          fail(line, fmt::format("expected {} values in frame {}, found {}", channels,
                                 frames_read + 1, tokens.size()));
        } else if (tokens.size() < channels) {
          // A cut-off last line: its last token may be half a number, the others must be sound.
          tokens.pop_back();
          for (std::string_view token : tokens) frame_value(token, line);
          cut_line = line;
          cut_values = tokens.size() + 1;
        } else {
          for (std::string_view token : tokens) values.push_back(frame_value(token, line));
          ++frames_read;
        }
      }
      pos = end;
      if (pos < text_.size()) {
        if (text_[pos] == '\r' && pos + 1 < text_.size() && text_[pos + 1] == '\n') ++pos;
        ++pos;
        ++line;
      }
    }

    const bool lenient = options_.lenient;
    if (cut_line) {
      const std::string what =
          fmt::format("expected {} values in frame {}, found {}: the last line is cut off",
                      channels, frames_read + 1, cut_values);
      if (!lenient) fail(*cut_line, what, true);
      warnings_.push_back(fmt::format("{}:{}: {}; dropped it", source_, *cut_line, what));
    }
    if (extra_lines > 0) {
      const std::string what = fmt::format(
          "expected {} frame{} as the header says, found {} more data line{}", header_frames,
          header_frames == 1 ? "" : "s", extra_lines, extra_lines == 1 ? "" : "s");
      if (!lenient) fail(first_extra_line, what, true);
      warnings_.push_back(fmt::format("{}:{}: {}; ignored them", source_, first_extra_line, what));
    }
    if (frames_read < header_frames) {
      const std::string what = fmt::format("expected {} frames as the header says, found {}",
                                           header_frames, frames_read);
      if (!lenient) fail(last_data_line, what, true);
      warnings_.push_back(fmt::format("{}: {}; read the {} present", source_, what, frames_read));
    }

    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    motion.channel_values =
        Eigen::Map<const RowMajor>(values.data(), frames_read, static_cast<Eigen::Index>(channels));
  }

  // Splits at white space, stopping once more than `max_tokens` tokens are found.
  static void split_line(std::string_view line, std::vector<std::string_view>& tokens,
                         std::size_t max_tokens) {
    tokens.clear();
    std::size_t i = 0;
    while (i < line.size() && tokens.size() <= max_tokens) {
      while (i < line.size() && is_space(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      if (i > start) tokens.push_back(line.substr(start, i - start));
    }
  }

  double frame_value(std::string_view token, std::int64_t line) const {
    double value = 0.0;
    switch (text_table::parse_number(token, value)) {
      case NumberStatus::kOk:
        return value;
      case NumberStatus::kNotANumber:
        fail(line, fmt::format("expected a number in the frame data, got {}", quoted(token)));
      case NumberStatus::kNotFinite:
        fail(line,
             fmt::format("expected a finite number in the frame data, got {}", quoted(token)));
    }
    fail(line, "unreachable");
  }

  // BVH files disagree on what a joint's position channels mean: added to its OFFSET (the
  // reading skeleton.hpp's forward kinematics implements, and CMU's, whose root OFFSET is 0) or
  // the joint's whole local translation, replacing the OFFSET (MotionBuilder-style exports with
  // 6 channels on every joint, e.g. the Bandai Namco set, whose bones' position channels repeat
  // their offsets to 1e-5). Read as added, such a file has every bone twice its length. A file
  // is taken to replace its offsets when most non-root joints with position channels and a
  // nonzero OFFSET hold that OFFSET (within 1 %) in every frame; each joint's OFFSET then
  // becomes its frame-0 translation and its position channels the change from it, so the
  // positions are the file's and the rest pose is frame 0's. Returns the skeleton to guess the
  // unit from: for such a file the bones only, without the translations that move (the
  // hips' place in the room is not the body's size).
  Skeleton read_absolute_translations(SkeletalMotion& motion) {
    auto& joints = motion.skeleton.joints;
    const Eigen::Index frames = motion.channel_values.rows();
    if (frames == 0) return motion.skeleton;
    const std::vector<int> first = motion.skeleton.channel_offsets();
    // column of each position axis of joint j, or -1
    auto position_columns = [&](std::size_t j) {
      std::array<Eigen::Index, 3> columns{-1, -1, -1};
      for (std::size_t c = 0; c < joints[j].channels.size(); ++c) {
        const Channel channel = joints[j].channels[c];
        const auto axis = static_cast<std::size_t>(channel);
        if (axis < 3) columns[axis] = first[j] + static_cast<Eigen::Index>(c);
      }
      return columns;
    };
    int candidates = 0;
    int matching = 0;
    Skeleton sizing = motion.skeleton;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const auto columns = position_columns(j);
      if (columns[0] >= 0 || columns[1] >= 0 || columns[2] >= 0) {
        sizing.joints[j].offset.setZero();  // a bone's offset is put back below if it is rigid
      }
      const double length = joints[j].offset.norm();
      if (joints[j].parent < 0 || columns[0] < 0 || columns[1] < 0 || columns[2] < 0 ||
          !(length > 0.0)) {
        continue;
      }
      ++candidates;
      double worst = 0.0;
      for (Eigen::Index f = 0; f < frames; ++f) {
        const Eigen::Vector3d t(motion.channel_values(f, columns[0]),
                                motion.channel_values(f, columns[1]),
                                motion.channel_values(f, columns[2]));
        worst = std::max(worst, (t - joints[j].offset).norm());
      }
      if (worst <= 0.01 * length) {
        ++matching;
        sizing.joints[j].offset = joints[j].offset;
      }
    }
    if (matching == 0 || 2 * matching <= candidates) return motion.skeleton;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const auto columns = position_columns(j);
      for (std::size_t axis = 0; axis < 3; ++axis) {
        if (columns[axis] < 0) continue;
        const double rest = motion.channel_values(0, columns[axis]);
        joints[j].offset[static_cast<Eigen::Index>(axis)] = rest;
        motion.channel_values.col(columns[axis]).array() -= rest;
      }
    }
    warnings_.push_back(fmt::format(
        "{}: the position channels of {} of {} joints repeat their offsets; read as each "
        "joint's whole translation (replacing its OFFSET), not as added to it",
        source_, matching, candidates));
    return sizing;
  }

  double choose_unit(const Skeleton& skeleton) {
    if (options_.mm_per_unit) {
      const double mm = *options_.mm_per_unit;
      if (!(mm > 0.0) || !std::isfinite(mm)) {
        throw InvalidArgument(
            fmt::format("{}: the unit must be a positive length, got {} mm", source_, mm));
      }
      return mm;
    }
    const LengthUnitGuess guess = guess_length_unit(skeleton);
    warnings_.push_back(fmt::format(
        "{}: BVH does not state its unit; assuming {} ({} mm) from the skeleton's size; pass "
        "--unit to override",
        source_, guess.unit, guess.mm_per_unit));
    return guess.mm_per_unit;
  }

  std::string_view text_;
  const std::string& source_;
  const ReadOptions& options_;
  std::vector<std::string>& warnings_;
  Lexer lexer_;
  std::vector<std::int64_t> joint_lines_;  // where each joint was declared, for messages
};

void append_number(std::string& out, double value) {
  fmt::format_to(std::back_inserter(out), "{:.6f}", value);
}

bool writable_name(const std::string& name) {
  if (name.empty() || name == "{" || name == "}") return false;
  for (char c : name) {
    if (is_space(c)) return false;
  }
  return true;
}

void check_writable(const SkeletalMotion& motion, const std::vector<std::vector<int>>& children) {
  const auto& joints = motion.skeleton.joints;
  int roots = 0;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const Joint& joint = joints[j];
    const auto fail = [&](const std::string& why) {
      throw InvalidArgument(fmt::format("cannot write joint '{}' as BVH: {}", joint.name, why));
    };
    if (joint.parent < 0) ++roots;
    if (!writable_name(joint.name)) fail("a BVH name must be one word");
    if (!joint.axis.isIdentity(1e-12)) fail("BVH has no bone axis (an ASF skeleton)");
    if (!joint.offset.allFinite()) fail("its offset is not finite");
    if (joint.end_site) {
      if (joint.parent < 0) fail("an End Site cannot be the root");
      if (!joint.channels.empty()) fail("an End Site has no channels");
      if (!children[j].empty()) fail("an End Site has no children");
    } else if (joint.channels.size() != 3 && joint.channels.size() != 6) {
      fail(fmt::format("BVH joints have 3 or 6 channels, not {}", joint.channels.size()));
    }
  }
  if (roots != 1) {
    throw InvalidArgument(fmt::format("cannot write BVH: {} roots, BVH has one", roots));
  }
  if (!motion.channel_values.allFinite()) {
    throw InvalidArgument("cannot write BVH: the channel values are not all finite");
  }
  if (!(motion.fps > 0.0) || !std::isfinite(1.0 / motion.fps)) {
    throw InvalidArgument(
        fmt::format("cannot write BVH: frame rate {} is not positive", motion.fps));
  }
}

}  // namespace

SkeletalMotion parse_bvh(std::string_view text, const std::string& source_name,
                         const ReadOptions& options, std::vector<std::string>& warnings) {
  return BvhParser(text, source_name, options, warnings).parse();
}

SkeletalMotion read_bvh(const std::filesystem::path& path, const ReadOptions& options,
                        std::vector<std::string>& warnings) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw IoError(fmt::format("{}: is a directory, not a BVH file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open for reading", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IoError(fmt::format("{}: read failed", path.string()));
  return parse_bvh(buffer.str(), path.string(), options, warnings);
}

LengthUnitGuess guess_length_unit(const Skeleton& skeleton) {
  std::vector<Eigen::Vector3d> rest(skeleton.joints.size(), Eigen::Vector3d::Zero());
  Eigen::Vector3d low = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d high = Eigen::Vector3d::Constant(0.0);
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    const bool has_parent = joint.parent >= 0 && static_cast<std::size_t>(joint.parent) < j;
    rest[j] =
        (has_parent ? rest[static_cast<std::size_t>(joint.parent)] : Eigen::Vector3d::Zero()) +
        joint.offset;
    if (j == 0) low = high = rest[j];
    low = low.cwiseMin(rest[j]);
    high = high.cwiseMax(rest[j]);
  }
  LengthUnitGuess guess;
  guess.extent_units = (high - low).maxCoeff();
  guess.unit = "mm";
  guess.mm_per_unit = 1.0;
  if (!(guess.extent_units > 0.0) || !std::isfinite(guess.extent_units)) return guess;

  // A standing adult, the size the CMU subjects and most capture skeletons have.
  constexpr double kTypicalExtentMm = 1700.0;
  static constexpr std::array<std::pair<const char*, double>, 5> kUnits{
      {{"mm", 1.0}, {"cm", 10.0}, {"m", 1000.0}, {"inch", 25.4}, {"cmu", kCmuUnitMm}}};
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [name, mm] : kUnits) {
    const double distance = std::abs(std::log(guess.extent_units * mm / kTypicalExtentMm));
    if (distance < best) {
      best = distance;
      guess.unit = name;
      guess.mm_per_unit = mm;
    }
  }
  return guess;
}

std::string format_bvh(const SkeletalMotion& motion) {
  const auto& joints = motion.skeleton.joints;
  if (motion.channel_values.cols() != motion.skeleton.channel_count()) {
    throw DimensionError("format_bvh: channel columns", motion.skeleton.channel_count(),
                         motion.channel_values.cols());
  }
  std::vector<std::vector<int>> children(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const int parent = joints[j].parent;
    if (parent >= static_cast<int>(j) || parent < -1) {
      throw InvalidArgument(
          fmt::format("cannot write BVH: joint '{}' comes before its parent", joints[j].name));
    }
    if (parent >= 0) children[static_cast<std::size_t>(parent)].push_back(static_cast<int>(j));
  }
  check_writable(motion, children);

  std::string out = "HIERARCHY\n";
  const std::vector<int> first_channel = motion.skeleton.channel_offsets();
  std::vector<int> columns;  // the channel columns in written (depth-first) order
  columns.reserve(static_cast<std::size_t>(motion.channel_values.cols()));

  struct Open {
    int joint;
    std::size_t next_child;
  };
  std::vector<Open> open;
  const auto indent = [&](std::size_t depth) { out.append(std::min(depth, kMaxIndent), '\t'); };
  const auto begin_joint = [&](int j) {
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    const std::size_t depth = open.size();
    indent(depth);
    if (joint.end_site) {
      out += "End Site\n";
    } else {
      out += joint.parent < 0 ? "ROOT " : "JOINT ";
      out += joint.name;
      out += '\n';
    }
    indent(depth);
    out += "{\n";
    indent(depth + 1);
    out += "OFFSET";
    for (int axis = 0; axis < 3; ++axis) {
      out += ' ';
      append_number(out, joint.offset[axis]);
    }
    out += '\n';
    if (!joint.end_site) {
      indent(depth + 1);
      fmt::format_to(std::back_inserter(out), "CHANNELS {}", joint.channels.size());
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        out += ' ';
        out += channel_name(joint.channels[k]);
        columns.push_back(first_channel[static_cast<std::size_t>(j)] + static_cast<int>(k));
      }
      out += '\n';
    }
    open.push_back({j, 0});
  };

  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].parent < 0) begin_joint(static_cast<int>(j));
  }
  while (!open.empty()) {
    Open& top = open.back();
    const auto& kids = children[static_cast<std::size_t>(top.joint)];
    if (top.next_child < kids.size()) {
      begin_joint(kids[top.next_child++]);
    } else {
      open.pop_back();
      indent(open.size());
      out += "}\n";
    }
  }

  fmt::format_to(std::back_inserter(out), "MOTION\nFrames: {}\nFrame Time: {:.10g}\n",
                 motion.channel_values.rows(), 1.0 / motion.fps);
  for (Eigen::Index f = 0; f < motion.channel_values.rows(); ++f) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (k > 0) out += ' ';
      append_number(out, motion.channel_values(f, columns[k]));
    }
    out += '\n';
  }
  return out;
}

void write_bvh(const std::filesystem::path& path, const SkeletalMotion& motion) {
  const std::string text = format_bvh(motion);  // validates before any file is touched
  write_file_atomically(
      path, [&](std::ostream& stream) { stream << text; }, true);
}

}  // namespace duet
