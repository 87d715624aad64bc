// duet.Clip, the array conversions every binding shares, and reading and writing motion files
// (any format the library reads; the hhi recordings as prepared pairs).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "bindings.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/io/hhi.hpp"
#include "duet/io/motion_file.hpp"

namespace duet::python {

py::array matrix_view(const Eigen::MatrixXd& m, py::handle owner) {
  const auto s = static_cast<py::ssize_t>(sizeof(double));
  py::array a(py::dtype::of<double>(), {m.rows(), m.cols()}, {s, s * m.rows()}, m.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array vector_view(const Eigen::VectorXd& v, py::handle owner) {
  py::array a(py::dtype::of<double>(), {v.size()}, {static_cast<py::ssize_t>(sizeof(double))},
              v.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array_t<double> poses_array(const Eigen::Ref<const Eigen::MatrixXd>& positions_mm) {
  const Eigen::Index frames = positions_mm.rows(), points = positions_mm.cols() / 3;
  py::array_t<double> out({frames, points, Eigen::Index{3}});
  auto o = out.mutable_unchecked<3>();
  for (Eigen::Index f = 0; f < frames; ++f)
    for (Eigen::Index p = 0; p < points; ++p)
      for (Eigen::Index c = 0; c < 3; ++c) o(f, p, c) = positions_mm(f, 3 * p + c);
  return out;
}

py::array positions_view(const MotionClip& clip, py::handle owner) {
  // Column-major T × 3P: point p's coordinate c of frame f is at f + T·(3p + c).
  const auto s = static_cast<py::ssize_t>(sizeof(double));
  const Eigen::Index frames = clip.frames();
  py::array a(py::dtype::of<double>(), {frames, clip.points(), Eigen::Index{3}},
              {s, s * 3 * frames, s * frames}, clip.positions_mm.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array_t<double, py::array::f_style | py::array::forcecast> float_array(py::handle obj,
                                                                           const std::string& arg,
                                                                           int ndim) {
  py::array array = py::isinstance<py::array>(obj)
                        ? py::reinterpret_borrow<py::array>(obj)
                        : py::array(py::module_::import("numpy").attr("asarray")(obj));
  const char kind = array.dtype().kind();
  if (kind != 'f') {
    throw py::type_error(
        fmt::format("{}: expected an array of floats (float64, in mm), got dtype {}", arg,
                    py::str(array.dtype()).cast<std::string>()));
  }
  if (array.ndim() != ndim) {
    throw py::value_error(fmt::format("{}: expected {} dimensions, got an array of shape {}", arg,
                                      ndim, py::str(array.attr("shape")).cast<std::string>()));
  }
  return py::array_t<double, py::array::f_style | py::array::forcecast>::ensure(array);
}

Eigen::MatrixXd poses_from_array(py::handle obj, const std::string& arg, Eigen::Index points) {
  const auto array = float_array(obj, arg, 3);
  const Eigen::Index frames = array.shape(0), count = array.shape(1);
  if (array.shape(2) != 3 || (points >= 0 && count != points)) {
    throw py::value_error(
        fmt::format("{}: expected shape (frames, {}, 3) (x, y, z of each point in mm), got {}", arg,
                    points >= 0 ? std::to_string(points) : std::string("points"),
                    py::str(array.attr("shape")).cast<std::string>()));
  }
  Eigen::MatrixXd out(frames, 3 * count);
  const auto a = array.unchecked<3>();
  for (Eigen::Index f = 0; f < frames; ++f)
    for (Eigen::Index p = 0; p < count; ++p)
      for (Eigen::Index c = 0; c < 3; ++c) out(f, 3 * p + c) = a(f, p, c);
  return out;
}

MotionClip clip_argument(py::handle obj, const std::string& arg,
                         const std::vector<std::string>* names, double fps) {
  if (py::isinstance<Clip>(obj)) return obj.cast<const Clip&>().clip;
  if (names == nullptr) {
    throw py::type_error(fmt::format("{}: expected a duet.Clip, got {}", arg,
                                     py::str(py::type::of(obj)).cast<std::string>()));
  }
  MotionClip clip;
  clip.point_names = *names;
  clip.fps = fps;
  clip.positions_mm = poses_from_array(obj, arg, static_cast<Eigen::Index>(names->size()));
  return clip;
}

MotionClip with_points(const MotionClip& clip, const std::vector<std::string>& names,
                       const std::string& arg) {
  if (clip.point_names == names) return clip;
  try {
    return select_points(clip, names, arg);
  } catch (const InvalidArgument& e) {
    throw py::value_error(e.what());
  }
}

void require_finite(const MotionClip& clip, const std::string& arg) {
  const auto& m = clip.positions_mm;
  if (m.allFinite()) return;
  for (Eigen::Index t = 0; t < m.rows(); ++t) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(t, c))) {
        throw py::value_error(fmt::format(
            "{}: frame {} point '{}' is NaN or infinite (fill gaps first: clip.fill_gaps())", arg,
            t, clip.point_names[static_cast<std::size_t>(c / 3)]));
      }
    }
  }
}

std::function<void(const BaumWelchProgress&)> interruptible_progress(py::object user) {
  // Shared so the std::function copies the library makes never copy a py::object without the GIL.
  auto callback = std::make_shared<py::object>(std::move(user));
  return [callback](const BaumWelchProgress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!callback->is_none()) (*callback)(p.iteration, p.max_iterations, p.log_likelihood);
  };
}

std::vector<PairArgument> pairs_argument(py::handle obj, const std::string& arg) {
  std::vector<PairArgument> out;
  std::size_t i = 0;
  for (py::handle item : py::iter(obj)) {
    const std::string name = fmt::format("{}[{}]", arg, i++);
    py::object a, b;
    if (py::isinstance<py::dict>(item)) {
      const auto d = py::reinterpret_borrow<py::dict>(item);
      if (!d.contains("a") || !d.contains("b"))
        throw py::value_error(fmt::format("{}: a dict pair needs keys 'a' and 'b'", name));
      a = d["a"];
      b = d["b"];
    } else if (py::isinstance<py::tuple>(item) || py::isinstance<py::list>(item)) {
      const auto s = py::reinterpret_borrow<py::sequence>(item);
      if (s.size() != 2)
        throw py::value_error(fmt::format("{}: a pair is (a, b), got {} items", name, s.size()));
      a = s[0];
      b = s[1];
    } else {
      throw py::type_error(fmt::format("{}: expected a pair (a, b) of duet.Clip, got {}", name,
                                       py::str(py::type::of(item)).cast<std::string>()));
    }
    PairArgument pair{clip_argument(a, name + ".a"), clip_argument(b, name + ".b"), name};
    require_finite(pair.a, name + ".a");
    require_finite(pair.b, name + ".b");
    out.push_back(std::move(pair));
  }
  if (out.empty()) throw py::value_error(fmt::format("{}: no pairs given", arg));
  return out;
}

namespace {

void warn_all(const std::vector<std::string>& warnings) {
  if (warnings.empty()) return;
  const py::object warn = py::module_::import("warnings").attr("warn");
  const py::object category = py::module_::import("duet._duet").attr("DuetWarning");
  for (const auto& w : warnings) warn(w, category, 1);
}

ReadOptions read_options(const std::optional<std::string>& unit, bool lenient,
                         const std::optional<std::string>& skeleton,
                         const std::optional<std::string>& columns,
                         const std::optional<std::string>& format) {
  ReadOptions options;
  if (unit) options.mm_per_unit = parse_length_unit(*unit);
  options.lenient = lenient;
  if (skeleton) options.skeleton = *skeleton;
  if (columns) options.column_spec = *columns;
  if (format) options.format = *format;
  return options;
}

std::string path_string(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

Clip make_clip(const py::object& positions, std::optional<std::vector<std::string>> point_names,
               double fps) {
  Clip out;
  out.clip.positions_mm = poses_from_array(positions, "positions");
  const Eigen::Index points = out.clip.positions_mm.cols() / 3;
  if (point_names) {
    if (static_cast<Eigen::Index>(point_names->size()) != points) {
      throw py::value_error(fmt::format("point_names: {} names for {} points in positions",
                                        point_names->size(), points));
    }
    out.clip.point_names = std::move(*point_names);
  } else {
    for (Eigen::Index p = 0; p < points; ++p) out.clip.point_names.push_back(fmt::format("p{}", p));
  }
  if (!(fps > 0.0 && std::isfinite(fps)))
    throw py::value_error(fmt::format("fps: must be positive and finite, got {}", fps));
  out.clip.fps = fps;
  validate(out.clip, "clip");
  return out;
}

Clip derived(const Clip& from, MotionClip clip) { return Clip{std::move(clip), from.source}; }

// As `duet eval respond --hhi` prepares them (fill gaps, resample to fps, cut both to the
// shorter).
MotionClip prepared(MotionClip clip, const std::string& name, double fps,
                    std::vector<std::string>& warnings) {
  const GapReport gaps = fill_gaps(clip);
  if (gaps.filled_samples > 0) {
    warnings.push_back(fmt::format("{}: filled {} missing point-frames in {} gaps by interpolation",
                                   name, gaps.filled_samples, gaps.gaps.size()));
  }
  return clip.fps == fps ? clip : resample(clip, fps);
}

py::list read_hhi(const py::object& root_arg, const std::optional<std::string>& action, double fps,
                  bool lenient, const std::optional<std::vector<int>>& people) {
  if (!(fps > 0.0)) throw py::value_error(fmt::format("fps: must be > 0, got {}", fps));
  const std::filesystem::path root = path_string(root_arg);
  std::vector<std::string> warnings;
  py::list out;
  struct Read {
    hhi::Recording recording;
    MotionClip a, b;
    std::string name;
  };
  std::vector<Read> read;
  {
    py::gil_scoped_release release;
    ReadOptions options;
    options.lenient = lenient;
    for (const hhi::Recording& recording : hhi::list_recordings(root)) {
      if (action && recording.action != *action) continue;
      if (people && std::find(people->begin(), people->end(), recording.pair) == people->end())
        continue;
      hhi::Pair pair = hhi::read_pair(recording, options, warnings);
      const std::string name =
          fmt::format("{}/pair_{}_rec_{}", recording.action, recording.pair, recording.recording);
      MotionClip a = prepared(std::move(pair.a), name + " (A)", fps, warnings);
      MotionClip b = prepared(std::move(pair.b), name + " (B)", fps, warnings);
      const Eigen::Index frames = std::min(a.frames(), b.frames());
      if (a.frames() != b.frames()) {
        warnings.push_back(fmt::format("{}: A has {} frames and B {} at {} fps; both cut to {}",
                                       name, a.frames(), b.frames(), fps, frames));
        a = slice_frames(a, 0, frames);
        b = slice_frames(b, 0, frames);
      }
      read.push_back({recording, std::move(a), std::move(b), name});
    }
  }
  warn_all(warnings);
  for (auto& r : read) {
    py::dict d;
    d["name"] = r.name;
    d["action"] = r.recording.action;
    d["pair"] = r.recording.pair;
    d["recording"] = r.recording.recording;
    d["leader_user"] = r.recording.leader_user();
    d["a"] = Clip{std::move(r.a), r.recording.user_files[r.recording.leader_user() - 1].string()};
    d["b"] = Clip{std::move(r.b), r.recording.user_files[2 - r.recording.leader_user()].string()};
    out.append(d);
  }
  if (out.empty()) {
    throw py::value_error(fmt::format("{}: no hhi recording matches action {}", root.string(),
                                      action ? *action : std::string("(any)")));
  }
  return out;
}

}  // namespace

void bind_clip(py::module_& m) {
  py::class_<Clip>(m, "Clip", R"doc(
A motion clip: named 3D points over time.

positions: (frames, points, 3) float64 array, millimetres, world frame with Y up; NaN marks a
    missing coordinate (a marker gap).
point_names: one unique name per point (default "p0", "p1", ...).
fps: frames per second (> 0).
)doc")
      .def(py::init(&make_clip), py::arg("positions"), py::arg("point_names") = py::none(),
           py::arg("fps") = 30.0,
           "Clip(positions, point_names=None, fps=30.0): positions (frames, points, 3) in mm.")
      .def_property_readonly(
          "positions",
          [](py::object self) { return positions_view(self.cast<Clip&>().clip, self); },
          "(frames, points, 3) float64, mm, read-only view (Clip.with_positions makes a changed "
          "copy).")
      .def_property_readonly(
          "point_names", [](const Clip& c) { return c.clip.point_names; },
          "Point names, in the order of positions' second axis.")
      .def_property_readonly(
          "fps", [](const Clip& c) { return c.clip.fps; }, "Frames per second.")
      .def_property_readonly(
          "frames", [](const Clip& c) { return c.clip.frames(); }, "Number of frames.")
      .def_property_readonly(
          "points", [](const Clip& c) { return c.clip.points(); }, "Number of points.")
      .def_property_readonly(
          "duration_s", [](const Clip& c) { return c.clip.duration_s(); }, "frames / fps, seconds.")
      .def_property_readonly(
          "source", [](const Clip& c) { return c.source; },
          "The file the clip was read from (\"\" when made in Python).")
      .def_property_readonly(
          "missing",
          [](const Clip& c) {
            Eigen::Index missing = 0;
            const auto& positions = c.clip.positions_mm;
            for (Eigen::Index p = 0; p < c.clip.points(); ++p)
              missing += positions.middleCols(3 * p, 3).array().isNaN().rowwise().any().count();
            return missing;
          },
          "Point-frames with a NaN coordinate (gaps).")
      .def("__len__", [](const Clip& c) { return c.clip.frames(); })
      .def("__repr__",
           [](const Clip& c) {
             return fmt::format("<duet.Clip {} frames × {} points at {} fps{}>", c.clip.frames(),
                                c.clip.points(), c.clip.fps,
                                c.source.empty() ? "" : " from " + c.source);
           })
      .def(
          "with_positions",
          [](const Clip& c, const py::object& positions) {
            Clip out = make_clip(positions, c.clip.point_names, c.clip.fps);
            out.source = c.source;
            return out;
          },
          py::arg("positions"),
          "A copy with new positions ((frames, points, 3), mm; same points and fps).")
      .def(
          "fill_gaps",
          [](const Clip& c) {
            MotionClip clip = c.clip;
            fill_gaps(clip);
            return derived(c, std::move(clip));
          },
          "A copy with every gap (NaN) filled by interpolation along time, as duet train does.")
      .def(
          "resample",
          [](const Clip& c, double fps) {
            if (!(fps > 0.0)) throw py::value_error(fmt::format("fps: must be > 0, got {}", fps));
            return derived(c, resample(c.clip, fps));
          },
          py::arg("fps"), "A copy resampled to fps frames per second (interpolated).")
      .def(
          "slice",
          [](const Clip& c, Eigen::Index first, std::optional<Eigen::Index> count) {
            return derived(c, slice_frames(c.clip, first, count.value_or(-1)));
          },
          py::arg("first"), py::arg("count") = py::none(),
          "Frames [first, first + count) (count None: to the end) as a new clip.")
      .def(
          "select",
          [](const Clip& c, const std::vector<std::string>& names) {
            return derived(c, with_points(c.clip, names, "clip"));
          },
          py::arg("point_names"), "The named points, in that order, as a new clip.");

  m.def(
      "read_motion",
      [](const py::object& path, const std::optional<std::string>& unit, bool lenient,
         const std::optional<std::string>& skeleton, const std::optional<std::string>& columns,
         const std::optional<std::string>& format) {
        const std::string p = path_string(path);
        const ReadOptions options = read_options(unit, lenient, skeleton, columns, format);
        LoadedMotion loaded;
        {
          py::gil_scoped_release release;
          loaded = read_motion(p, options);
        }
        warn_all(loaded.warnings);
        return Clip{std::move(loaded.clip), p};
      },
      py::arg("path"), py::arg("unit") = py::none(), py::kw_only(), py::arg("lenient") = false,
      py::arg("skeleton") = py::none(), py::arg("columns") = py::none(),
      py::arg("format") = py::none(),
      R"doc(Reads a motion file of any format duet reads (BVH, ASF/AMC, C3D, TRC, pose CSV, point text).

unit: the source length unit where the file does not say its own: "mm", "cm", "m", "inch" or
    "cmu" (56.444 mm). The clip is always in millimetres.
lenient: read what can be read unambiguously from a slightly wrong file (each fix is a
    duet.DuetWarning).
skeleton: the ASF file of an AMC file (default: the .asf beside it).
columns: column spec of a point text file (default: hhi's layout).
format: force "bvh", "amc", "c3d", "trc", "csv" or "text" (default: by extension and content).
Returns a duet.Clip (gaps stay NaN). Raises duet.ParseError (with .path, .line or .offset) for
a malformed file, duet.IoError for one that cannot be opened.)doc");

  m.def(
      "write_motion",
      [](const py::object& path, const py::object& clip) {
        const std::string p = path_string(path);
        const MotionClip c = clip_argument(clip, "clip");
        py::gil_scoped_release release;
        write_motion(p, c);
      },
      py::arg("path"), py::arg("clip"),
      "Writes a duet.Clip by extension: .csv (pose CSV, as duet writes) or .trc. Written "
      "atomically (a temporary file renamed when complete).");

  m.def(
      "read_hhi", &read_hhi, py::arg("root"), py::arg("action") = py::none(), py::kw_only(),
      py::arg("fps") = 30.0, py::arg("lenient") = false, py::arg("people") = py::none(),
      R"doc(Reads the hhi interaction recordings under root (the hhi data folder) as prepared pairs.

action: "shaking", "waving", "rocket" or "parachute" (None: every action).
people: keep only these pairs of people (0-4; None: all).
fps: every clip is resampled to this rate; gaps are filled and A and B cut to the shorter, as
    duet eval respond --hhi does.
Returns a list of dicts {"name", "action", "pair", "recording", "leader_user", "a", "b"}: a is
the leader (person A), b the other user (person B), both duet.Clip in mm. Such a dict is a pair
for DualModel.fit and evaluate_response.)doc");
}

}  // namespace duet::python
