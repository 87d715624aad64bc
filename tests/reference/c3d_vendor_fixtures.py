#!/usr/bin/env python3
"""Writes the C3D fixtures of the vendor cases (tests/data/c3d/*.c3d) and the values a reader
must find in them (tests/reference/c3d_vendor_fixtures.json), from the C3D specification's byte
layout alone — no C3D library, and nothing shared with duet's reader.

Each fixture reproduces a class of real files that an earlier duet refused:

  repeated_labels.c3d      Motion Analysis Cortex / EVa RealTime: POINT:LABELS repeats names
  numeric_labels.c3d       SIMI: labels that are numbers, repeated
  nonfinite_points.c3d     Vicon Nexus 2.9 with pyCGM2 outputs stored as points: NaN and
                           infinite coordinates with a valid residual (missing samples)
  mips_int.c3d             SGI/MIPS (processor type 86, big-endian) as a Vicon 370 writes them,
  mips_float.c3d           integer and float storage; the last parameter's next-offset is itself
                           byte-swapped and points past the parameter section into the data
  dec_force_plates.c3d     DEC (processor 85, VAX floats), three TYPE-3 force plates, analog
                           rate equal to the point rate; the header's analog count (word 3) says
                           48 values a frame where ANALOG:USED x ANALOG:RATE / POINT:RATE and the
                           data hold 24

Layout used (C3D specification, "The C3D file format user guide", C3D.org):
  512-byte blocks. Header (block 1), 16-bit words: 1 = parameter block (byte) and key 0x50
  (byte); 2 = points; 3 = analog values per 3D frame (all channels); 4, 5 = first and last frame;
  6 = max interpolation gap; 7-8 = scale (float); 9 = data start block; 10 = analog samples per
  3D frame; 11-12 = frame rate (float).
  Parameter section: bytes 1-4 = 1, 0x50, block count, processor type (84 Intel, 85 DEC,
  86 MIPS). Then entries: int8 name length, int8 id (group < 0, parameter > 0 = its group), the
  name, int16 offset from this word to the next entry (0 = last), for a parameter an int8 type
  (-1 char, 1 byte, 2 int16, 4 float), uint8 dimension count, the dimensions, the data (first
  dimension fastest), then uint8 description length and the description.
  Data: per frame, per point x y z residual (int16 x scale, or floats), then the analog words.
  A negative residual is a gap.
  Intel: little-endian IEEE; MIPS: big-endian IEEE; DEC: 16-bit words little-endian, VAX F
  floats (value = 0.1f x 2^(e-128), the high word first).

Values are exact in float and int16 x 0.25 arithmetic, so the expected positions hold exactly.
Run: python3 tests/reference/c3d_vendor_fixtures.py   (rewrites both outputs)
"""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "c3d")

INTEL, DEC, MIPS = 84, 85, 86


def vax_f(value):
    """VAX F_floating bytes: frexp gives value = m 2^e with m in [0.5, 1), which is VAX's
    0.1f mantissa; the exponent is biased by 128 and the leading 1 of the fraction is hidden."""
    if value == 0.0:
        return bytes(4)
    m, e = math.frexp(abs(value))
    fraction = int(round(math.ldexp(m, 24))) - 0x800000
    assert 0 <= fraction < 0x800000 and 0 < e + 128 < 256
    bits = (0x80000000 if value < 0 else 0) | (e + 128) << 23 | fraction
    high, low = bits >> 16, bits & 0xFFFF
    return struct.pack("<HH", high, low)


class Writer:
    def __init__(self, proc):
        self.proc = proc
        self.out = bytearray()
        self.order = ">" if proc == MIPS else "<"

    def u8(self, v):
        self.out += struct.pack("B", v & 0xFF)

    def i16(self, v):
        self.out += struct.pack(self.order + "h", v)

    def f32(self, v):
        if self.proc == DEC:
            self.out += vax_f(v)
        else:
            self.out += struct.pack(self.order + "f", v)

    def text(self, s):
        self.out += s.encode("ascii")

    def pad(self):
        self.out += bytes(-len(self.out) % 512)


def char_param(strings, width):
    data = b"".join(s.ljust(width).encode("ascii") for s in strings)
    return (-1, [width, len(strings)], data)


def encode_values(w, kind, values):
    sub = Writer(w.proc)
    for v in values:
        sub.i16(v) if kind == 2 else sub.f32(v)
    return bytes(sub.out)


def write_c3d(path, proc, *, points, labels, frames, scale, rate, analog_channels=0,
              analog_words_header=None, analog_samples_header=None, analog_rate=None,
              extra_groups=(), units="mm", coordinates, residuals, analog_value=lambda f, a: 0,
              swap_last_offset=False):
    """coordinates(f, p) -> (x, y, z) as stored (int16 or float); residuals(f, p) -> residual."""
    w = Writer(proc)
    float_storage = scale < 0
    samples = 1 if analog_rate is None else int(analog_rate / rate)
    analog_words = analog_channels * samples
    if analog_words_header is None:
        analog_words_header = analog_words
    if analog_samples_header is None:
        analog_samples_header = samples if analog_channels else 0
    data_start = 3
    # Header.
    w.u8(2), w.u8(0x50), w.i16(points), w.i16(analog_words_header), w.i16(1), w.i16(frames)
    w.i16(10), w.f32(scale), w.i16(data_start), w.i16(analog_samples_header), w.f32(rate)
    w.pad()
    assert len(w.out) == 512
    # Parameters.
    groups = [
        ("POINT", [
            ("USED", 2, [], encode_values(w, 2, [points])),
            ("SCALE", 4, [], encode_values(w, 4, [scale])),
            ("RATE", 4, [], encode_values(w, 4, [rate])),
            ("DATA_START", 2, [], encode_values(w, 2, [data_start])),
            ("FRAMES", 2, [], encode_values(w, 2, [frames])),
            ("UNITS", -1, [len(units)], units.encode("ascii")),
            ("LABELS",) + char_param(labels, max(4, max(len(s) for s in labels))),
        ]),
        ("ANALOG", [("USED", 2, [], encode_values(w, 2, [analog_channels]))] +
         ([("RATE", 4, [], encode_values(w, 4, [analog_rate]))] if analog_rate else [])),
    ] + [(name, [(p, t, d, encode_values(w, t, v) if t != -1 else v) for p, t, d, v in params])
         for name, params in extra_groups]
    # POINT goes last so that its LABELS is the section's last parameter.
    groups = groups[1:] + groups[:1]
    w.u8(1), w.u8(0x50), w.u8(1), w.u8(proc)
    entries = []
    for gid, (gname, params) in enumerate(groups, start=1):
        entries.append((gname, -gid, None))
        for pname, ptype, dims, data in params:
            entries.append((pname, gid, (ptype, dims, data)))
    for k, (name, gid, param) in enumerate(entries):
        last = k == len(entries) - 1
        w.u8(len(name)), w.u8(gid), w.text(name)
        if param is None:
            body = b""
        else:
            ptype, dims, data = param
            assert len(data) == abs(ptype) * math.prod(dims)
            body = struct.pack("bB", ptype, len(dims)) + bytes(dims) + data
        offset = 2 + len(body) + 1  # from the offset word: itself, the body, description length
        if last and not swap_last_offset:
            w.i16(0)
        elif last:
            # A Vicon 370 writes the right offset in the wrong byte order.
            w.out += struct.pack("<h", offset)
        else:
            w.i16(offset)
        w.out += body
        w.u8(0)  # empty description
    w.pad()
    assert len(w.out) == 1024, "one parameter block"
    # Data.
    for f in range(frames):
        for p in range(points):
            for v in coordinates(f, p):
                w.i16(v) if not float_storage else w.f32(v)
            r = residuals(f, p)
            w.i16(r) if not float_storage else w.f32(r)
        for a in range(analog_words):
            v = analog_value(f, a)
            w.i16(v) if not float_storage else w.f32(v)
    w.pad()
    with open(path, "wb") as file:
        file.write(w.out)
    return bytes(w.out)


def expected(names, rate, frames, points, value_mm, missing):
    rows = []
    for f in range(frames):
        row = []
        for p in range(points):
            row += [None] * 3 if missing(f, p) else list(value_mm(f, p))
        rows.append(row)
    return {"point_names": names, "fps": rate, "frames": frames, "positions_mm": rows}


def main():
    os.makedirs(DATA, exist_ok=True)
    out = {}

    # Cortex-style repeated labels, float storage in mm.
    labels = ["LASI", "RKNE", "RKNE", "LKNE", "RKNE"]
    def xyz(f, p):
        return (100.0 * p + 0.5 * f, -20.0 * p + 0.25, 1000.0 + 8.125 * f)
    write_c3d(os.path.join(DATA, "repeated_labels.c3d"), INTEL, points=5, labels=labels,
              frames=6, scale=-0.1, rate=120.0, coordinates=xyz,
              residuals=lambda f, p: -1.0 if (f, p) == (3, 2) else 0.5)
    out["repeated_labels.c3d"] = expected(
        ["LASI", "RKNE", "RKNE_2", "LKNE", "RKNE_3"], 120.0, 6, 5, xyz,
        lambda f, p: (f, p) == (3, 2))

    # SIMI-style numeric labels, int16 storage x 0.25, in cm.
    labels = ["1", "2", "1", "3", "2"]
    def ixyz(f, p):
        return (40 * p + f, -8 * p - f, 4000 + 3 * f)
    write_c3d(os.path.join(DATA, "numeric_labels.c3d"), INTEL, points=5, labels=labels,
              frames=4, scale=0.25, rate=50.0, units="cm", coordinates=ixyz,
              residuals=lambda f, p: 0)
    out["numeric_labels.c3d"] = expected(
        ["1", "2", "1_2", "3", "2_2"], 50.0, 4, 5,
        lambda f, p: tuple(v * 0.25 * 10.0 for v in ixyz(f, p)), lambda f, p: False)

    # pyCGM2 model outputs stored as points: non-finite coordinates with a valid residual.
    labels = ["LASI", "LTOES_CGM_2.4A", "RTOES_CGM_2.4A"]
    nan, inf = float("nan"), float("inf")
    bad = {(0, 1): (nan, nan, nan), (2, 2): (inf, 0.0, 0.0), (3, 1): (1.0, -inf, 2.0),
           (4, 2): (nan, 5.0, 6.0)}
    def nxyz(f, p):
        return bad.get((f, p), (10.0 * p + f, 2.5 * f, -3.75 * p))
    write_c3d(os.path.join(DATA, "nonfinite_points.c3d"), INTEL, points=3, labels=labels,
              frames=6, scale=-1.0, rate=100.0, coordinates=nxyz,
              residuals=lambda f, p: -1.0 if (f, p) == (5, 0) else 0.0)
    out["nonfinite_points.c3d"] = expected(
        labels, 100.0, 6, 3, nxyz, lambda f, p: (f, p) in bad or (f, p) == (5, 0))

    # Vicon 370 on SGI/MIPS: big-endian words and floats, last offset byte-swapped. 200 frames,
    # so that the swapped offset (0x1300 bytes on) lands inside the point data.
    labels = ["HEAD", "LSHO", "RSHO"]
    # Words with no zero byte, so that the data read as a parameter is not a chain's end.
    def mxyz(f, p):
        return (2000 + 4 * f + 300 * p, -3000 + 2 * p, 1500 - 4 * f)
    write_c3d(os.path.join(DATA, "mips_int.c3d"), MIPS, points=3, labels=labels, frames=200,
              scale=0.25, rate=60.0, coordinates=mxyz,
              residuals=lambda f, p: 0x0203 if f % 50 else -1,
              swap_last_offset=True)
    out["mips_int.c3d"] = expected(labels, 60.0, 200, 3,
                                   lambda f, p: tuple(v * 0.25 for v in mxyz(f, p)),
                                   lambda f, p: f % 50 == 0)
    def mfxyz(f, p):
        # Fractions of 2^-12 and 2^-13 leave no zero low byte in the big-endian floats.
        return (1111.125 + 0.5 * f - 300.0 * p, -2222.000244140625 + 2.0 * p,
                777.6251220703125 - 0.25 * f)
    write_c3d(os.path.join(DATA, "mips_float.c3d"), MIPS, points=3, labels=labels, frames=200,
              scale=-0.5, rate=60.0, coordinates=mfxyz,
              residuals=lambda f, p: 1.375 if f % 50 else -1.0, swap_last_offset=True)
    out["mips_float.c3d"] = expected(labels, 60.0, 200, 3, mfxyz, lambda f, p: f % 50 == 0)

    # DEC, three TYPE-3 force plates (8 channels each), analog rate = point rate.
    labels = ["RHEE", "LHEE", "RTOE", "LTOE"]
    def dxyz(f, p):
        return (8 * f + 100 * p, 500 - p, 12 * p - 2 * f)
    write_c3d(os.path.join(DATA, "dec_force_plates.c3d"), DEC, points=4, labels=labels,
              frames=152, scale=0.25, rate=50.0, analog_channels=24, analog_rate=50.0,
              analog_words_header=48, analog_samples_header=2,
              extra_groups=[("FORCE_PLATFORM", [("USED", 2, [], [3]),
                                                ("TYPE", 2, [3], [3, 3, 3])])],
              coordinates=dxyz, residuals=lambda f, p: 0,
              analog_value=lambda f, a: -1000 - a)
    out["dec_force_plates.c3d"] = expected(labels, 50.0, 152, 4,
                                           lambda f, p: tuple(v * 0.25 for v in dxyz(f, p)),
                                           lambda f, p: False)

    with open(os.path.join(HERE, "c3d_vendor_fixtures.json"), "w") as file:
        json.dump(out, file, indent=None, separators=(",", ":"))
        file.write("\n")


if __name__ == "__main__":
    main()
