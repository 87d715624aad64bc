// What the Python module's source files share: the clip wrapper, conversions between numpy
// arrays and the library's value types (with errors naming the Python argument), read-only views
// of parameters, and the callback that lets Ctrl-C interrupt a long fit.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/model/gaussian_hmm.hpp"

namespace duet::python {

namespace py = pybind11;

/// A motion clip as Python sees it: the library's MotionClip (positions in mm, rows are frames)
/// and the path it was read from ("" when made in Python), which a fitted model records as its
/// input like `duet train` does.
struct Clip {
  MotionClip clip;
  std::string source;
};

/// A read-only numpy view of a column-major Eigen matrix (or vector) owned by `owner`.
py::array matrix_view(const Eigen::MatrixXd& m, py::handle owner);
py::array vector_view(const Eigen::VectorXd& v, py::handle owner);
/// A fresh (frames, points, 3) float64 array of a T × 3P pose matrix.
py::array_t<double> poses_array(const Eigen::Ref<const Eigen::MatrixXd>& positions_mm);
/// A read-only (frames, points, 3) view of a clip's positions owned by `owner`.
py::array positions_view(const MotionClip& clip, py::handle owner);

/// A float64 copy of `obj` after checking it is a numpy array (or array-like) of real floating
/// values with `ndim` dimensions; TypeError / ValueError naming `arg` otherwise.
py::array_t<double, py::array::f_style | py::array::forcecast> float_array(py::handle obj,
                                                                           const std::string& arg,
                                                                           int ndim);

/// T × 3P from a (frames, points, 3) array; ValueError naming `arg` for a wrong shape, or
/// (with `points` ≥ 0) a wrong point count.
Eigen::MatrixXd poses_from_array(py::handle obj, const std::string& arg, Eigen::Index points = -1);

/// A clip argument: a duet.Clip, or a (frames, points, 3) array whose points are `names` in
/// order at `fps` (both required for an array: else TypeError).
MotionClip clip_argument(py::handle obj, const std::string& arg,
                         const std::vector<std::string>* names = nullptr, double fps = 0.0);
/// The clip's columns in the order of `names` (ValueError naming `arg` and the missing point).
MotionClip with_points(const MotionClip& clip, const std::vector<std::string>& names,
                       const std::string& arg);
/// ValueError naming `arg`, the frame and the point of the first NaN or infinity.
void require_finite(const MotionClip& clip, const std::string& arg);

/// The Baum–Welch progress callback of a fit running without the GIL: it takes the GIL, lets
/// Python handle a pending signal (Ctrl-C raises KeyboardInterrupt out of the fit) and calls
/// `user` (iteration, max_iterations, log_likelihood) when it is not None.
std::function<void(const BaumWelchProgress&)> interruptible_progress(py::object user);

/// A pair argument: a tuple (a, b) of clips, or a mapping / object with "a" and "b".
struct PairArgument {
  MotionClip a, b;
  std::string name;
};
std::vector<PairArgument> pairs_argument(py::handle obj, const std::string& arg);

void bind_errors(py::module_& m);
void bind_clip(py::module_& m);
void bind_models(py::module_& m);
void bind_response(py::module_& m);
void bind_track(py::module_& m);

}  // namespace duet::python
