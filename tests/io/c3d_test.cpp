// C3D reader on files built byte by byte here (a small independent writer: its VAX encoder uses
// frexp, the reader decodes with ldexp): three processor types × int and float storage, gaps,
// an analog section to skip, units, lenient cases, and every truncation of a small file.
#include "duet/io/c3d.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "duet/io/error.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

enum Proc : std::uint8_t { kIntel = 84, kDec = 85, kMips = 86 };

struct Spec {
  Proc proc = kIntel;
  bool float_storage = false;
  std::vector<std::string> labels = {"LASI", "RASI", "HEAD"};
  int frames = 4;
  int declared_frames = 4;
  int analog_per_frame = 2;
  std::string units = "mm";
  bool parameters = true;
  float rate = 100.0f;
  int param_data_start = 3;  ///< POINT:DATA_START (the data are at block 3)
};

class Writer {
 public:
  explicit Writer(Proc p) : p_(p) {}
  std::vector<std::uint8_t> bytes;
  void u8(int v) { bytes.push_back(static_cast<std::uint8_t>(v)); }
  void i16(int v) {
    const auto u = static_cast<std::uint16_t>(v);
    if (p_ == kMips) {
      u8(u >> 8), u8(u & 0xff);
    } else {
      u8(u & 0xff), u8(u >> 8);
    }
  }
  void f32(double v) {
    if (p_ == kDec) {
      std::uint32_t bits = 0;
      if (v != 0.0) {
        int e = 0;
        const double m = std::frexp(std::abs(v), &e);  // v = m · 2^e, m in [0.5, 1): VAX's 0.1f
        const auto fraction = static_cast<std::uint32_t>(std::ldexp(m, 24)) - 0x800000u;
        bits = (v < 0 ? 1u << 31 : 0u) | static_cast<std::uint32_t>(e + 128) << 23 | fraction;
      }
      u8((bits >> 16) & 0xff), u8(bits >> 24), u8(bits & 0xff), u8((bits >> 8) & 0xff);
      return;
    }
    const auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(v));
    if (p_ == kMips) {
      u8(bits >> 24), u8((bits >> 16) & 0xff), u8((bits >> 8) & 0xff), u8(bits & 0xff);
    } else {
      u8(bits & 0xff), u8((bits >> 8) & 0xff), u8((bits >> 16) & 0xff), u8(bits >> 24);
    }
  }
  void pad_to_block() { bytes.resize((bytes.size() + 511) / 512 * 512, 0); }

 private:
  Proc p_;
};

/// Coordinates of point p at frame f in mm (multiples of 0.1 so int16 × 0.1 is exact-ish and
/// floats are exact); point 1 has a gap at frame 2.
double coordinate(int f, int p, int k) { return 10.0 * f + 100.0 * p + k + 0.5; }
bool is_gap(int f, int p) { return f == 2 && p == 1; }

std::vector<std::uint8_t> build(const Spec& s) {
  Writer w(s.proc);
  const int points = static_cast<int>(s.labels.size());
  const double scale = s.float_storage ? -0.1 : 0.1;
  // Header block.
  w.u8(2), w.u8(0x50), w.i16(points), w.i16(s.analog_per_frame), w.i16(1), w.i16(s.declared_frames),
      w.i16(0), w.f32(scale), w.i16(3), w.i16(s.analog_per_frame), w.f32(s.rate);
  w.pad_to_block();
  // Parameter block.
  w.u8(1), w.u8(0x50), w.u8(1), w.u8(s.parameters ? s.proc : 0);
  auto group = [&](const std::string& name, int id) {
    w.u8(static_cast<int>(name.size())), w.u8(-id);
    for (char c : name) w.u8(c);
    w.i16(3), w.u8(0);  // offset to next (2 + 1 description byte), empty description
  };
  auto param = [&](const std::string& name, int type, const std::vector<int>& dims, auto&& data,
                   int data_bytes, bool last = false) {
    w.u8(static_cast<int>(name.size())), w.u8(1);
    for (char c : name) w.u8(c);
    w.i16(last ? 0 : 2 + 2 + static_cast<int>(dims.size()) + data_bytes + 1);
    w.u8(type), w.u8(static_cast<int>(dims.size()));
    for (int d : dims) w.u8(d);
    data();
    w.u8(0);
  };
  group("POINT", 1);
  param(
      "USED", 2, {}, [&] { w.i16(points); }, 2);
  param(
      "SCALE", 4, {}, [&] { w.f32(scale); }, 4);
  param(
      "RATE", 4, {}, [&] { w.f32(s.rate); }, 4);
  param(
      "DATA_START", 2, {}, [&] { w.i16(s.param_data_start); }, 2);
  param(
      "FRAMES", 2, {}, [&] { w.i16(s.declared_frames); }, 2);
  param(
      "UNITS", -1, {static_cast<int>(s.units.size())},
      [&] {
        for (char c : s.units) w.u8(c);
      },
      static_cast<int>(s.units.size()));
  param(
      "LABELS", -1, {4, points},
      [&] {
        for (const auto& l : s.labels)
          for (int i = 0; i < 4; ++i)
            w.u8(i < static_cast<int>(l.size()) ? l[static_cast<std::size_t>(i)] : ' ');
      },
      4 * points, true);
  w.pad_to_block();
  // Data: per frame, points × (x y z residual), then the analog samples.
  for (int f = 0; f < s.frames; ++f) {
    for (int p = 0; p < points; ++p) {
      for (int k = 0; k < 3; ++k) {
        const double v = coordinate(f, p, k);
        if (s.float_storage)
          w.f32(v);
        else
          w.i16(static_cast<int>(std::lround(v / 0.1)));
      }
      const double residual = is_gap(f, p) ? -1.0 : 3.0;
      if (s.float_storage)
        w.f32(residual);
      else
        w.i16(static_cast<int>(residual));
    }
    for (int a = 0; a < s.analog_per_frame; ++a) {
      if (s.float_storage)
        w.f32(-7777.0 + a);
      else
        w.i16(-7777 + a);
    }
  }
  return w.bytes;
}

void expect_points(const MotionClip& clip, int frames, double mm_per_unit, double tolerance) {
  ASSERT_EQ(clip.frames(), frames);
  ASSERT_EQ(clip.points(), 3);
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < 3; ++p) {
      for (int k = 0; k < 3; ++k) {
        const double got = clip.positions_mm(f, 3 * p + k);
        if (is_gap(f, p)) {
          EXPECT_TRUE(std::isnan(got));
        } else {
          EXPECT_NEAR(got, coordinate(f, p, k) * mm_per_unit, tolerance)
              << f << " " << p << " " << k;
        }
      }
    }
  }
}

struct Case {
  Proc proc;
  bool float_storage;
};
class C3dFormats : public ::testing::TestWithParam<Case> {};

TEST_P(C3dFormats, ReadsPointsLabelsRateAndGaps) {
  Spec s;
  s.proc = GetParam().proc;
  s.float_storage = GetParam().float_storage;
  std::vector<std::string> warnings;
  const auto bytes = build(s);
  const MotionClip clip = parse_c3d(bytes, "t.c3d", {}, warnings);
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"LASI", "RASI", "HEAD"}));
  EXPECT_EQ(clip.fps, 100.0);
  // int16 × 0.1 in float arithmetic: 1e-4 mm covers float's 0.1 (7 digits of 500 mm).
  expect_points(clip, 4, 1.0, 1e-4);
}

TEST_P(C3dFormats, HeaderOnlyWhenParameterSectionCorruptLenient) {
  Spec s;
  s.proc = GetParam().proc;
  s.float_storage = GetParam().float_storage;
  s.parameters = false;  // processor byte 0: the section is unusable
  const auto bytes = build(s);
  std::vector<std::string> warnings;
  try {
    parse_c3d(bytes, "t.c3d", {}, warnings);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_TRUE(e.lenient_could_read());
    EXPECT_TRUE(e.where().byte_offset.has_value());
  }
  ReadOptions lenient;
  lenient.lenient = true;
  const MotionClip clip = parse_c3d(bytes, "t.c3d", lenient, warnings);
  EXPECT_EQ(clip.point_names, (std::vector<std::string>{"P1", "P2", "P3"}));
  EXPECT_EQ(clip.fps, 100.0);
  expect_points(clip, 4, 1.0, 1e-4);
  EXPECT_FALSE(warnings.empty());
}

INSTANTIATE_TEST_SUITE_P(AllProcessors, C3dFormats,
                         ::testing::Values(Case{kIntel, false}, Case{kIntel, true},
                                           Case{kDec, false}, Case{kDec, true}, Case{kMips, false},
                                           Case{kMips, true}));

TEST(C3dTest, UnitsAreConvertedToMillimetres) {
  Spec s;
  s.float_storage = true;
  s.units = "m";
  std::vector<std::string> warnings;
  expect_points(parse_c3d(build(s), "t.c3d", {}, warnings), 4, 1000.0, 1e-9);  // exact floats
  s.units = "cm";
  expect_points(parse_c3d(build(s), "t.c3d", {}, warnings), 4, 10.0, 1e-9);
}

TEST(C3dTest, FrameCountLargerThanDataReadsTheWholeFramesWithAWarning) {
  Spec s;
  s.declared_frames = 10;
  const auto bytes = build(s);
  std::vector<std::string> warnings;
  expect_points(parse_c3d(bytes, "t.c3d", {}, warnings), 4, 1.0, 1e-4);
  ASSERT_EQ(warnings.size(), 1u);
  // The end of the 4 whole frames: data at block 3, frames of 3 points × 4 words + 2 analog.
  EXPECT_NE(warnings[0].find("t.c3d (byte offset " + std::to_string(1024 + 4 * (3 * 8 + 2 * 2))),
            std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("holds 4 whole frames, but its frame count says 10"),
            std::string::npos)
      << warnings[0];
}

TEST(C3dTest, RepeatedLabelsAreMadeUniqueByDefaultWithAWarning) {
  Spec s;
  s.labels = {"A", "A", "B"};
  std::vector<std::string> warnings;
  EXPECT_EQ(parse_c3d(build(s), "t.c3d", {}, warnings).point_names,
            (std::vector<std::string>{"A", "A_2", "B"}));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("t.c3d"), std::string::npos);
  EXPECT_NE(warnings[0].find("A (2x: A_2)"), std::string::npos) << warnings[0];
}

TEST(C3dTest, DataStartParameterThatDisagreesWithTheHeaderAndTheFileIsOverruled) {
  // POINT:DATA_START says block 5 where the header and the data say 3: from block 5 the file
  // holds too few frames, from block 3 exactly its 4.
  for (const Proc proc : {kIntel, kDec, kMips}) {
    Spec s;
    s.proc = proc;
    s.param_data_start = 5;
    s.frames = s.declared_frames = 40;
    std::vector<std::string> warnings;
    const MotionClip clip = parse_c3d(build(s), "t.c3d", {}, warnings);
    ASSERT_EQ(clip.frames(), 40);
    EXPECT_NEAR(clip.positions_mm(39, 3 * 2 + 1), coordinate(39, 2, 1), 1e-4);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("POINT:DATA_START says data start block 5, the header block 3"),
              std::string::npos)
        << warnings[0];
  }
}

TEST(C3dTest, WrongKeyIsRejectedAtByteOne) {
  auto bytes = build(Spec{});
  bytes[1] = 0x51;
  std::vector<std::string> warnings;
  try {
    parse_c3d(bytes, "t.c3d", {}, warnings);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().byte_offset, 1);
  }
}

TEST(C3dTest, EveryTruncationFailsCleanlyOrReadsWholeFrames) {
  for (bool float_storage : {false, true}) {
    Spec s;
    s.float_storage = float_storage;
    const auto bytes = build(s);
    for (std::size_t n = 0; n <= bytes.size(); ++n) {
      const std::span<const std::uint8_t> prefix(bytes.data(), n);
      for (bool lenient : {false, true}) {
        ReadOptions options;
        options.lenient = lenient;
        std::vector<std::string> warnings;
        try {
          const MotionClip clip = parse_c3d(prefix, "t.c3d", options, warnings);
          EXPECT_LE(clip.frames(), 4);
        } catch (const ParseError& e) {
          EXPECT_TRUE(e.where().byte_offset.has_value()) << n;
        }
      }
    }
  }
}

}  // namespace
}  // namespace duet
