#include "duet/io/c3d.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#include "duet/io/error.hpp"

namespace duet {
namespace {

constexpr std::size_t kBlock = 512;
constexpr std::uint8_t kKey = 0x50;

enum class Processor { Intel = 84, Dec = 85, Mips = 86 };

const char* processor_name(Processor p) {
  switch (p) {
    case Processor::Intel:
      return "Intel";
    case Processor::Dec:
      return "DEC";
    case Processor::Mips:
      return "MIPS";
  }
  return "?";
}

/// Bounds-checked little/big-endian and VAX reads from the file's bytes. Every read names what
/// it wanted, so a short file fails with the offset and the missing field.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, const std::string& source, Processor processor)
      : bytes_(bytes), source_(source), processor_(processor) {}

  std::size_t size() const { return bytes_.size(); }
  Processor processor() const { return processor_; }

  void need(std::size_t offset, std::size_t count, const char* what) const {
    if (offset > bytes_.size() || count > bytes_.size() - offset) {
      throw ParseError(
          source_,
          FileLocation{std::nullopt, static_cast<std::int64_t>(std::min(offset, bytes_.size()))},
          fmt::format("expected {} ({} bytes at byte offset {}), but the file ends at {} bytes",
                      what, count, offset, bytes_.size()));
    }
  }
  std::uint8_t u8(std::size_t offset, const char* what) const {
    need(offset, 1, what);
    return bytes_[offset];
  }
  std::int8_t i8(std::size_t offset, const char* what) const {
    return static_cast<std::int8_t>(u8(offset, what));
  }
  std::uint16_t u16(std::size_t offset, const char* what) const {
    need(offset, 2, what);
    const unsigned a = bytes_[offset], b = bytes_[offset + 1];
    return static_cast<std::uint16_t>(processor_ == Processor::Mips ? (a << 8) | b : (b << 8) | a);
  }
  std::int16_t i16(std::size_t offset, const char* what) const {
    return static_cast<std::int16_t>(u16(offset, what));
  }
  float f32(std::size_t offset, const char* what) const {
    need(offset, 4, what);
    const std::uint32_t b0 = bytes_[offset], b1 = bytes_[offset + 1], b2 = bytes_[offset + 2],
                        b3 = bytes_[offset + 3];
    switch (processor_) {
      case Processor::Intel:
        return std::bit_cast<float>(b0 | b1 << 8 | b2 << 16 | b3 << 24);
      case Processor::Mips:
        return std::bit_cast<float>(b3 | b2 << 8 | b1 << 16 | b0 << 24);
      case Processor::Dec:
        return vax_float(b1 << 24 | b0 << 16 | b3 << 8 | b2);
    }
    return 0.0f;
  }
  std::string text(std::size_t offset, std::size_t count, const char* what) const {
    need(offset, count, what);
    return std::string(reinterpret_cast<const char*>(bytes_.data() + offset), count);
  }

 private:
  /// VAX F_floating (words swapped into `bits`): sign, 8-bit exponent biased by 128, and a
  /// 0.1f mantissa with a hidden bit, i.e. value = (2^23 + f) · 2^(e − 128 − 24). e = 0 is zero
  /// (or, with the sign set, a reserved operand, read as NaN).
  static float vax_float(std::uint32_t bits) {
    const bool negative = bits >> 31;
    const int exponent = static_cast<int>((bits >> 23) & 0xff);
    const std::uint32_t fraction = bits & 0x7fffff;
    if (exponent == 0) return negative ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
    const double value = std::ldexp(static_cast<double>(fraction | 0x800000), exponent - 128 - 24);
    return static_cast<float>(negative ? -value : value);
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& source_;
  Processor processor_;
};

struct Parameter {
  std::int8_t type = 0;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<std::size_t> dims;
  std::size_t data_offset = 0;
  std::size_t elements = 1;
};

/// The parameter section: "GROUP:NAME" (upper case) → parameter.
struct Parameters {
  Processor processor = Processor::Intel;
  std::map<std::string, Parameter> by_name;
  const Parameter* find(const std::string& name) const {
    const auto it = by_name.find(name);
    return it == by_name.end() ? nullptr : &it->second;
  }
};

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

std::string trimmed(const std::string& s) {
  const auto keep = [](unsigned char c) { return c > ' ' && c < 0x7f; };
  std::size_t a = 0, b = s.size();
  while (a < b && !keep(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && !keep(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

[[noreturn]] void fail_at(const std::string& source, std::size_t offset,
                          const std::string& expected, bool lenient_could_read = false) {
  throw ParseError(source, FileLocation{std::nullopt, static_cast<std::int64_t>(offset)}, expected,
                   lenient_could_read);
}

/// Reads the parameter chain from `start` (the section's first byte) to `section_end`. The chain
/// ends at a zero name length, a zero next-offset, or a next-offset that leads outside the
/// section: Vicon 370 (MIPS) files store the last parameter's offset byte-swapped, pointing into
/// the point data, and following it would read the data as parameters. `notes` collects what
/// broke the standard.
Parameters parse_parameters(std::span<const std::uint8_t> bytes, const std::string& source,
                            std::size_t start, std::size_t section_end,
                            std::vector<std::string>& notes) {
  const ByteReader probe(bytes, source, Processor::Intel);
  const auto processor_byte = probe.u8(start + 3, "the parameter section's processor type");
  if (processor_byte < 84 || processor_byte > 86) {
    fail_at(source, start + 3,
            fmt::format("expected a processor type 84 (Intel), 85 (DEC) or 86 (MIPS), found {}",
                        processor_byte));
  }
  Parameters params;
  params.processor = static_cast<Processor>(processor_byte);
  const ByteReader in(bytes, source, params.processor);
  const std::size_t end = std::min(section_end, bytes.size());
  std::map<int, std::string> group_names;
  std::vector<std::pair<int, std::pair<std::string, Parameter>>> pending;
  std::size_t pos = start + 4;
  while (pos + 2 <= end) {
    const int name_length = std::abs(static_cast<int>(in.i8(pos, "a parameter name length")));
    const int id = in.i8(pos + 1, "a group id");
    if (name_length == 0) break;
    if (id == 0) fail_at(source, pos + 1, "expected a non-zero group id in the parameter section");
    const std::string name =
        upper(in.text(pos + 2, static_cast<std::size_t>(name_length), "a parameter name"));
    const std::size_t offset_pos = pos + 2 + static_cast<std::size_t>(name_length);
    const int next = in.i16(offset_pos, "the offset to the next parameter");
    if (id < 0) {
      group_names[-id] = name;
    } else {
      Parameter p;
      p.type = in.i8(offset_pos + 2, "a parameter type");
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
        fail_at(source, offset_pos + 2,
                fmt::format("expected a parameter type -1, 1, 2 or 4 for '{}', found {}", name,
                            p.type));
      }
      const std::size_t dim_count = in.u8(offset_pos + 3, "a parameter's dimension count");
      for (std::size_t d = 0; d < dim_count; ++d) {
        const std::size_t dim = in.u8(offset_pos + 4 + d, "a parameter dimension");
        p.dims.push_back(dim);
        // Bound the product by the file size before it can overflow.
        p.elements *= dim;
        if (p.elements > bytes.size())
          fail_at(source, offset_pos + 4 + d,
                  fmt::format("parameter '{}' is larger than the file", name));
      }
      p.data_offset = offset_pos + 4 + dim_count;
      in.need(p.data_offset, p.elements * static_cast<std::size_t>(std::abs(p.type)),
              "parameter data");
      pending.push_back({id, {name, p}});
    }
    if (next == 0) break;
    // The offset counts from the offset field itself.
    const auto target = static_cast<std::int64_t>(offset_pos) + next;
    if (target >= static_cast<std::int64_t>(end) || target < static_cast<std::int64_t>(start)) {
      // Pointing exactly at the section's end is a common way to end the chain.
      if (target != static_cast<std::int64_t>(end)) {
        notes.push_back(fmt::format(
            "(byte offset {}): the offset after parameter '{}' leads to byte {}, outside the "
            "parameter section (bytes {} to {}); the parameters end there",
            offset_pos, name, target, start, end));
      }
      break;
    }
    if (next < 0)
      fail_at(source, offset_pos,
              fmt::format("expected a positive offset to the next parameter after '{}', found {}",
                          name, next));
    pos = static_cast<std::size_t>(target);
  }
  for (auto& [id, named] : pending) {
    const auto g = group_names.find(id);
    if (g == group_names.end())
      continue;  // a parameter of an undeclared group is unreachable by name
    params.by_name[g->second + ":" + named.first] = named.second;
  }
  return params;
}

/// A numeric parameter's element i as a double (int16 read signed unless `unsigned16`).
std::optional<double> number(const Parameters& params, const ByteReader& in,
                             const std::string& name, std::size_t i = 0, bool unsigned16 = false) {
  const Parameter* p = params.find(name);
  if (!p || p->type == -1 || i >= p->elements) return std::nullopt;
  const std::size_t at = p->data_offset + i * static_cast<std::size_t>(p->type);
  switch (p->type) {
    case 1:
      return in.u8(at, "parameter data");
    case 2:
      return unsigned16 ? double(in.u16(at, "parameter data"))
                        : double(in.i16(at, "parameter data"));
    default:
      return in.f32(at, "parameter data");
  }
}

/// A count parameter (POINT:USED, FRAMES, DATA_START, ANALOG:USED) as a whole number from 0 to
/// `limit`. Integer parameters are read unsigned; a float one (some writers store FRAMES so)
/// must hold a whole number in range, else the file cannot be read unambiguously.
std::optional<std::size_t> count(const Parameters& params, const ByteReader& in,
                                 const std::string& source, const std::string& name, double limit) {
  const auto v = number(params, in, name, 0, true);
  if (!v) return std::nullopt;
  if (!(*v >= 0.0 && *v <= limit && *v == std::floor(*v))) {
    fail_at(
        source, params.find(name)->data_offset,
        fmt::format("expected {} to be a whole number from 0 to {}, found {}", name, limit, *v));
  }
  return static_cast<std::size_t>(*v);
}

/// A character parameter as strings: dims[0] characters each.
std::vector<std::string> strings(const Parameters& params, const ByteReader& in,
                                 const std::string& name) {
  const Parameter* p = params.find(name);
  std::vector<std::string> out;
  if (!p || p->type != -1) return out;
  if (p->dims.empty()) return {trimmed(in.text(p->data_offset, p->elements, "parameter text"))};
  const std::size_t length = p->dims[0];
  if (length == 0) return out;
  for (std::size_t k = 0; k < p->elements / length; ++k) {
    out.push_back(trimmed(in.text(p->data_offset + k * length, length, "parameter text")));
  }
  return out;
}

struct Header {
  std::size_t param_block = 0;
  std::size_t points = 0;
  std::size_t analog_per_frame = 0;
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;
  double scale = 0.0;
  std::size_t data_start_block = 0;
  double rate = 0.0;
};

Header read_header(const ByteReader& in) {
  Header h;
  h.param_block = in.u8(0, "the parameter block number");
  h.points = in.u16(2, "the header point count");
  h.analog_per_frame = in.u16(4, "the header analog count");
  h.first_frame = in.u16(6, "the header first frame");
  h.last_frame = in.u16(8, "the header last frame");
  h.scale = in.f32(12, "the header scale");
  h.data_start_block = in.u16(16, "the header data start block");
  h.rate = in.f32(20, "the header frame rate");
  return h;
}

/// Whether the header alone describes a readable layout (used to guess the processor when the
/// parameter section is unusable, and to say whether --lenient could read the file).
bool plausible(const Header& h, std::size_t size) {
  return h.data_start_block >= 2 && (h.data_start_block - 1) * kBlock <= size &&
         h.first_frame >= 1 && h.last_frame >= h.first_frame && std::isfinite(h.scale) &&
         h.scale != 0.0 && std::abs(h.scale) < 1e6 && std::isfinite(h.rate) && h.rate > 1e-3 &&
         h.rate < 1e6;
}

double unit_mm(const std::string& unit, const std::string& source, std::size_t offset,
               const ReadOptions& options, std::vector<std::string>& warnings) {
  const std::string u = upper(unit);
  if (u == "MM") return 1.0;
  if (u == "CM") return 10.0;
  if (u == "M") return 1000.0;
  if (u == "IN" || u == "INCH") return 25.4;
  if (u.empty()) {
    if (options.mm_per_unit) return *options.mm_per_unit;
    return 1.0;
  }
  if (options.mm_per_unit) {
    warnings.push_back(fmt::format("{}: unknown POINT:UNITS '{}'; using the unit given ({} mm)",
                                   source, unit, *options.mm_per_unit));
    return *options.mm_per_unit;
  }
  fail_at(
      source, offset,
      fmt::format("expected POINT:UNITS mm, cm, m or in, found '{}' (give the unit with --unit)",
                  unit));
}

/// Where the parameter section ends: the larger of its own block count (byte 2 of the section)
/// and the header's data start, both of which real files sometimes get wrong in one direction
/// (too small); the file's end when neither says anything.
std::size_t parameter_section_end(std::span<const std::uint8_t> bytes, const std::string& source,
                                  std::size_t param_block) {
  const std::size_t start = (param_block - 1) * kBlock;
  if (start + 4 > bytes.size()) return bytes.size();
  std::size_t end = 0;
  if (bytes[start + 2] > 0) end = start + bytes[start + 2] * kBlock;
  const std::uint8_t processor_byte = bytes[start + 3];
  if (processor_byte >= 84 && processor_byte <= 86) {
    const Header h = read_header(ByteReader(bytes, source, static_cast<Processor>(processor_byte)));
    if (h.data_start_block > param_block) end = std::max(end, (h.data_start_block - 1) * kBlock);
  }
  return end == 0 ? bytes.size() : std::min(end, bytes.size());
}

/// One reading of the point data's place and frame size.
struct Layout {
  std::size_t data_start_block = 0;
  std::size_t analog_per_frame = 0;  ///< analog words after the points of each frame
  std::string data_start_from;       ///< which field gave each number (for the warning)
  std::string analog_from;
};

}  // namespace

MotionClip parse_c3d(std::span<const std::uint8_t> bytes, const std::string& source_name,
                     const ReadOptions& options, std::vector<std::string>& warnings) {
  if (bytes.size() < kBlock) {
    fail_at(source_name, bytes.size(),
            fmt::format("expected a C3D file of at least one 512-byte header block, found {} bytes",
                        bytes.size()));
  }
  if (bytes[1] != kKey)
    fail_at(source_name, 1,
            fmt::format("expected the C3D key 0x50 in byte 1, found 0x{:02x}", bytes[1]));

  const std::size_t param_block = bytes[0];
  std::optional<Parameters> params;
  std::optional<ParseError> param_error;
  std::vector<std::string> param_notes;
  try {
    if (param_block < 2)
      fail_at(
          source_name, 0,
          fmt::format("expected a parameter block number >= 2 in byte 0, found {}", param_block));
    params = parse_parameters(bytes, source_name, (param_block - 1) * kBlock,
                              parameter_section_end(bytes, source_name, param_block), param_notes);
  } catch (const ParseError& e) {
    param_error = e;
  }
  for (const auto& note : param_notes) warnings.push_back(fmt::format("{} {}", source_name, note));

  Processor processor = Processor::Intel;
  Header header;
  if (params) {
    processor = params->processor;
    header = read_header(ByteReader(bytes, source_name, processor));
  } else {
    // Word-swapped VAX floats or byte-swapped MIPS words make the wrong guess implausible.
    bool found = false;
    for (Processor p : {Processor::Intel, Processor::Dec, Processor::Mips}) {
      header = read_header(ByteReader(bytes, source_name, p));
      if (plausible(header, bytes.size())) {
        processor = p;
        found = true;
        break;
      }
    }
    // Reading from the header alone guesses the processor and names the points P1…: only with
    // --lenient.
    if (!found || !options.lenient) {
      throw ParseError(
          source_name, param_error->where(),
          param_error->expected() + (found ? "; the header alone describes the points" : ""),
          found);
    }
    warnings.push_back(
        fmt::format("{}: unusable parameter section ({}); read {} points from the header ({} "
                    "processor, by plausibility), named P1…",
                    source_name, param_error->what(), header.points, processor_name(processor)));
  }
  const ByteReader in(bytes, source_name, processor);

  std::size_t points = header.points;
  double scale = header.scale;
  double rate = header.rate;
  std::size_t frames =
      header.last_frame >= header.first_frame ? header.last_frame - header.first_frame + 1 : 0;
  std::vector<std::string> labels;
  std::string units;
  std::size_t units_offset = 0;
  std::size_t labels_offset = 0;
  // The layouts to try, the standard's first: parameters over the header.
  std::vector<Layout> layouts;
  const Layout from_header{header.data_start_block, header.analog_per_frame, "the header",
                           "the header"};
  if (params) {
    if (auto v = count(*params, in, source_name, "POINT:USED", 65535)) points = *v;
    if (auto v = number(*params, in, "POINT:SCALE")) scale = *v;
    if (auto v = number(*params, in, "POINT:RATE")) rate = *v;
    if (auto v = count(*params, in, source_name, "POINT:FRAMES", 16777216)) frames = *v;
    labels = strings(*params, in, "POINT:LABELS");
    if (const Parameter* p = params->find("POINT:LABELS")) labels_offset = p->data_offset;
    // More than 255 labels continue in LABELS2, LABELS3, …
    for (int k = 2; labels.size() < points; ++k) {
      auto more = strings(*params, in, fmt::format("POINT:LABELS{}", k));
      if (more.empty()) break;
      labels.insert(labels.end(), more.begin(), more.end());
    }
    const auto u = strings(*params, in, "POINT:UNITS");
    if (!u.empty()) units = u[0];
    if (const Parameter* p = params->find("POINT:UNITS")) units_offset = p->data_offset;
    if (points != header.points) {
      warnings.push_back(fmt::format("{}: header says {} points, POINT:USED {}; using POINT:USED",
                                     source_name, header.points, points));
    }
    Layout from_params = from_header;
    if (auto v = count(*params, in, source_name, "POINT:DATA_START", 65535)) {
      from_params.data_start_block = *v;
      from_params.data_start_from = "POINT:DATA_START";
    }
    // Analog words per point frame: channels × (analog rate ÷ point rate), a whole number.
    const auto channels = count(*params, in, source_name, "ANALOG:USED", 65535);
    const auto analog_rate = number(*params, in, "ANALOG:RATE");
    if (channels && *channels == 0) {
      from_params.analog_per_frame = 0;
      from_params.analog_from = "ANALOG:USED";
    } else if (channels && analog_rate && std::isfinite(rate) && rate > 0.0) {
      const double ratio = *analog_rate / rate;
      const double samples = std::round(ratio);
      if (std::isfinite(ratio) && samples >= 1.0 && samples <= 65535.0 &&
          std::abs(ratio - samples) < 1e-3) {
        from_params.analog_per_frame = *channels * static_cast<std::size_t>(samples);
        from_params.analog_from = "ANALOG:USED × ANALOG:RATE / POINT:RATE";
      }
    }
    layouts.push_back(from_params);
    // The other combinations, for files whose parameters and header disagree.
    layouts.push_back({from_params.data_start_block, from_header.analog_per_frame,
                       from_params.data_start_from, from_header.analog_from});
    layouts.push_back({from_header.data_start_block, from_params.analog_per_frame,
                       from_header.data_start_from, from_params.analog_from});
  }
  layouts.push_back(from_header);
  if (!std::isfinite(rate) || !(rate > 0.0))
    fail_at(source_name, 20, fmt::format("expected a positive frame rate, found {}", rate));
  if (!std::isfinite(scale) || scale == 0.0)
    fail_at(source_name, 12,
            fmt::format("expected a non-zero finite point scale, found {}", scale));
  const double mm = unit_mm(units, source_name, units_offset, options, warnings);

  const bool float_storage = scale < 0.0;
  const std::size_t word = float_storage ? 4 : 2;
  auto frame_bytes_of = [&](const Layout& l) { return (points * 4 + l.analog_per_frame) * word; };
  auto whole_frames = [&](const Layout& l) -> std::size_t {
    const std::size_t offset = (l.data_start_block - 1) * kBlock;
    const std::size_t frame_bytes = frame_bytes_of(l);
    if (frame_bytes == 0) return frames;
    return std::min(frames, (bytes.size() - offset) / frame_bytes);
  };
  auto usable = [&](const Layout& l) {
    return l.data_start_block >= 2 && (l.data_start_block - 1) * kBlock <= bytes.size();
  };
  const Layout& primary = layouts.front();
  // The standard's reading unless the file contradicts it: where the parameters and the header
  // disagree, the first reading under which the file holds all its frames, else the first that
  // points inside the file at all.
  const Layout* layout = nullptr;
  for (const Layout& l : layouts) {
    if (!layout && usable(l) && whole_frames(l) == frames) layout = &l;
  }
  for (const Layout& l : layouts) {
    if (!layout && usable(l)) layout = &l;
  }
  if (!layout) {
    if (primary.data_start_block < 2)
      fail_at(source_name, 16,
              fmt::format("expected a data start block >= 2, found {}", primary.data_start_block));
    fail_at(source_name, 16,
            fmt::format("expected the point data at block {} (byte {}), but the file has {} bytes",
                        primary.data_start_block, (primary.data_start_block - 1) * kBlock,
                        bytes.size()));
  }
  // What two readings disagree about, in words ("" when they agree).
  auto disagreement = [](const Layout& a, const Layout& b) {
    std::string what;
    if (a.data_start_block != b.data_start_block)
      what += fmt::format("{} says data start block {}, {} block {}", a.data_start_from,
                          a.data_start_block, b.data_start_from, b.data_start_block);
    if (a.analog_per_frame != b.analog_per_frame)
      what += fmt::format("{}{} gives {} analog values a frame, {} {}", what.empty() ? "" : "; ",
                          a.analog_from, a.analog_per_frame, b.analog_from, b.analog_per_frame);
    return what;
  };
  if (layout != &primary) {
    warnings.push_back(fmt::format(
        "{}: the parameters and the header disagree ({}); read the layout under which the file "
        "holds {} of its {} frames",
        source_name, disagreement(primary, *layout), whole_frames(*layout), frames));
  } else if (const std::string what = disagreement(primary, from_header); !what.empty()) {
    warnings.push_back(
        fmt::format("{}: the parameters and the header disagree ({}); read by the parameters",
                    source_name, what));
  }
  const std::size_t frame_bytes = frame_bytes_of(*layout);
  const std::size_t data_offset = (layout->data_start_block - 1) * kBlock;
  const std::size_t available = whole_frames(*layout);
  if (available == 0 && frames > 0) {
    // Not a file cut short: its counts describe frames larger than what follows the data start.
    fail_at(source_name, data_offset,
            fmt::format("expected {} frames of {} points ({} bytes a frame) from byte {}, but the "
                        "file holds no whole frame ({} bytes)",
                        frames, points, frame_bytes, data_offset, bytes.size()));
  }
  if (available < frames) {
    // A file cut short: the whole frames it holds are unambiguous.
    warnings.push_back(fmt::format(
        "{} (byte offset {}): the file holds {} whole frames, but its frame count says {}; read "
        "the {}",
        source_name, data_offset + available * frame_bytes, available, frames, available));
  }

  MotionClip clip;
  clip.fps = rate;
  for (std::size_t p = 0; p < points; ++p) {
    std::string name = p < labels.size() ? labels[p] : "";
    if (name.empty()) name = fmt::format("P{}", p + 1);
    clip.point_names.push_back(std::move(name));
  }
  const auto repeated = make_point_names_unique(clip.point_names);
  if (!repeated.empty()) {
    warnings.push_back(fmt::format(
        "{} (byte offset {}): point labels repeated in POINT:LABELS, later ones renamed: {}",
        source_name, labels_offset, fmt::join(repeated, "; ")));
  }

  const auto frames_read = static_cast<Eigen::Index>(available);
  clip.positions_mm.resize(frames_read, static_cast<Eigen::Index>(3 * points));
  const double coordinate_scale = float_storage ? mm : scale * mm;
  for (Eigen::Index f = 0; f < frames_read; ++f) {
    const std::size_t base = data_offset + static_cast<std::size_t>(f) * frame_bytes;
    for (std::size_t p = 0; p < points; ++p) {
      const std::size_t at = base + p * 4 * word;
      double xyz[3];
      double residual;
      if (float_storage) {
        for (int k = 0; k < 3; ++k)
          xyz[k] = in.f32(at + static_cast<std::size_t>(k) * 4, "a point coordinate");
        residual = in.f32(at + 12, "a point residual");
      } else {
        for (int k = 0; k < 3; ++k)
          xyz[k] = in.i16(at + static_cast<std::size_t>(k) * 2, "a point coordinate");
        residual = in.i16(at + 6, "a point residual");
      }
      const auto col = static_cast<Eigen::Index>(3 * p);
      // A negative residual marks a gap; so does a coordinate that is not a number (NaN or
      // infinite, as model outputs stored as points write their missing samples).
      const bool missing = residual < 0.0 || std::isnan(residual) || !std::isfinite(xyz[0]) ||
                           !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]);
      for (int k = 0; k < 3; ++k) {
        clip.positions_mm(f, col + k) =
            missing ? std::numeric_limits<double>::quiet_NaN() : xyz[k] * coordinate_scale;
      }
    }
  }
  return clip;
}

MotionClip read_c3d(const std::filesystem::path& path, const ReadOptions& options,
                    std::vector<std::string>& warnings) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(fmt::format("{}: cannot open for reading", path.string()));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                                  std::istreambuf_iterator<char>());
  if (file.bad()) throw IoError(fmt::format("{}: read failed", path.string()));
  return parse_c3d(bytes, path.string(), options, warnings);
}

}  // namespace duet
