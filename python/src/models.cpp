// duet.GaussianHmm (the motion model `duet train hmm` writes: eigenspace + Gaussian HMM) and
// duet.DualModel (the response model of `duet train dual`), with read-only numpy views of their
// parameters and the same model files as the command line.
#include "models.hpp"

#include <fmt/format.h>

#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "duet/model/model_file.hpp"

namespace duet::python {
namespace {

CovarianceType parse_covariance(const std::string& name) {
  if (name == "full") return CovarianceType::Full;
  if (name == "diag" || name == "diagonal") return CovarianceType::Diagonal;
  throw py::value_error(fmt::format("covariance: 'full' or 'diag', got '{}'", name));
}

std::string covariance_name(CovarianceType type) {
  return type == CovarianceType::Full ? "full" : "diag";
}

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

void warn_all(const std::vector<std::string>& warnings) {
  if (warnings.empty()) return;
  const py::object warn = py::module_::import("warnings").attr("warn");
  const py::object category = py::module_::import("duet._duet").attr("DuetWarning");
  for (const auto& w : warnings) warn(w, category, 1);
}

py::array means_array(const GaussianEmission& emission) {
  py::array_t<double> out({emission.states(), emission.dims()});
  auto o = out.mutable_unchecked<2>();
  for (Eigen::Index j = 0; j < emission.states(); ++j)
    for (Eigen::Index d = 0; d < emission.dims(); ++d) o(j, d) = emission.state(j).mean()(d);
  out.attr("setflags")(py::arg("write") = false);
  return out;
}

py::array covariances_array(const GaussianEmission& emission) {
  const Eigen::Index n = emission.states(), d = emission.dims();
  py::array_t<double> out({n, d, d});
  auto o = out.mutable_unchecked<3>();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index r = 0; r < d; ++r)
      for (Eigen::Index c = 0; c < d; ++c) o(j, r, c) = emission.state(j).covariance()(r, c);
  out.attr("setflags")(py::arg("write") = false);
  return out;
}

py::dict report_dict(const BaumWelchReport& report) {
  py::dict d;
  d["log_likelihood"] = report.log_likelihood;
  d["iterations"] = report.iterations;
  d["converged"] = report.converged;
  d["events"] = report.events;
  return d;
}

// ---- GaussianHmm -------------------------------------------------------------------------------

PyGaussianHmm fit_gaussian_hmm(const py::object& clips_arg, int states, const std::string& frame,
                               double energy, std::optional<int> dims,
                               const std::string& covariance, int iterations, double tolerance,
                               std::uint64_t seed, int threads, double fps, py::object progress) {
  if (!(fps > 0.0)) throw py::value_error(fmt::format("fps: must be > 0, got {}", fps));
  std::vector<MotionClip> clips;
  std::vector<std::string> inputs;
  Eigen::Index total_frames = 0;
  std::size_t i = 0;
  for (py::handle item : py::iter(clips_arg)) {
    const std::string arg = fmt::format("clips[{}]", i++);
    MotionClip clip = clip_argument(item, arg);
    require_finite(clip, arg);
    if (clip.fps != fps) clip = resample(clip, fps);
    // As duet train hmm: every clip is laid out like the first, matching points by name.
    if (!clips.empty()) clip = with_points(clip, clips.front().point_names, arg);
    const std::string& source = item.cast<const Clip&>().source;
    inputs.push_back(source.empty() ? arg : source);
    total_frames += clip.frames();
    clips.push_back(std::move(clip));
  }
  if (clips.empty()) throw py::value_error("clips: no clips given");

  MotionModelOptions options;
  options.frame = parse_coordinate_frame(frame);
  options.eigenspace.energy = energy;
  if (dims) options.eigenspace.dims = *dims;
  options.hmm.states = states;
  options.hmm.covariance = parse_covariance(covariance);
  options.hmm.baum_welch.max_iterations = iterations;
  options.hmm.baum_welch.tolerance = tolerance;
  options.hmm.baum_welch.threads = threads;
  options.hmm.baum_welch.seed = seed;
  options.hmm.baum_welch.progress = interruptible_progress(std::move(progress));
  PyGaussianHmm out;
  {
    py::gil_scoped_release release;
    out.model = train_motion_model(clips, options, &out.report);
  }
  // The record `duet train hmm` writes, so the same inputs and seed give the same file.
  out.model.training = {{"inputs", inputs},
                        {"frames", total_frames},
                        {"drop_first", 0},
                        {"iterations", out.report.iterations},
                        {"converged", out.report.converged},
                        {"log_likelihood", out.report.log_likelihood},
                        {"events", out.report.events},
                        {"seed", seed}};
  warn_all(out.report.events);
  return out;
}

// The reduced frames of a clip argument, prepared as `duet score` prepares its inputs (the
// model's points in order, resampled to the model's rate; NaN refused).
Eigen::MatrixXd reduced_frames(const MotionModel& model, py::handle clip_arg) {
  MotionClip clip =
      with_points(clip_argument(clip_arg, "clip", &model.points, model.fps), model.points, "clip");
  require_finite(clip, "clip");
  if (clip.fps != model.fps) clip = resample(clip, model.fps);
  return model.eigenspace.project_frames(poses_in_frame(clip, model.frame));
}

}  // namespace

PyDualModel fit_dual(const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
                     const ResponseChoiceOptions& options, py::object progress) {
  PyDualModel out;
  auto each = [&progress](std::size_t done, std::size_t total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!progress.is_none()) progress(done, total);
  };
  ResponseChoice choice;
  {
    py::gil_scoped_release release;
    choice = choose_response_model(pairs, groups, options, each);
  }
  out.model = std::move(choice.model);
  out.report = std::move(choice.report);
  out.trained = true;
  return out;
}

ResponseChoiceOptions choice_options(std::optional<int> states, std::optional<std::string> frame,
                                     std::optional<std::string> covariance,
                                     std::optional<double> energy, std::optional<int> dims,
                                     bool separate_eigenspaces, std::optional<int> heading_frames,
                                     double transition_floor, int iterations, double tolerance,
                                     std::uint64_t seed, std::optional<std::string> synthesis,
                                     std::optional<int> neighbours, std::optional<double> lag,
                                     const std::string& turned_copies, int threads) {
  ResponseChoiceRequest r;
  r.states = states;
  if (frame) r.frame = parse_response_frame(*frame);
  r.heading_frames = heading_frames;
  if (covariance) r.covariance = parse_covariance(*covariance);
  r.dims = dims;
  r.energy = energy;
  if (synthesis) r.synthesis = parse_synthesis_kind(*synthesis);
  r.neighbours = neighbours;
  r.lag_seconds = lag;
  r.turned_copies = parse_turned_copies(turned_copies);
  r.separate_eigenspaces = separate_eigenspaces;
  r.transition_floor = transition_floor;
  r.iterations = iterations;
  r.tolerance = tolerance;
  r.seed = seed;
  r.threads = threads;
  return to_choice_options(r);
}

std::vector<NamedPair> named_pairs(py::handle pairs_arg, const std::string& arg,
                                   std::vector<int>& groups) {
  std::vector<NamedPair> out;
  std::vector<int> people;
  std::vector<std::string> names;  // a dict's "name" (read_hhi's, as eval respond reports it)
  bool all_people = true;
  for (py::handle item : py::iter(pairs_arg)) {
    const bool named = py::isinstance<py::dict>(item) && item.cast<py::dict>().contains("name");
    names.push_back(named ? item.cast<py::dict>()["name"].cast<std::string>() : std::string());
    if (py::isinstance<py::dict>(item) && item.cast<py::dict>().contains("pair")) {
      people.push_back(1000 + item.cast<py::dict>()["pair"].cast<int>());
    } else {
      all_people = false;
    }
  }
  for (auto& p : pairs_argument(pairs_arg, arg)) {
    const std::size_t i = out.size();
    groups.push_back(static_cast<int>(i));
    out.push_back({i < names.size() && !names[i].empty() ? names[i] : p.name,
                   {std::move(p.a), std::move(p.b)}});
  }
  if (all_people && people.size() == out.size()) groups = people;
  return out;
}

std::vector<TrainingPair> training_pairs(py::handle pairs_arg, const std::string& arg) {
  std::vector<TrainingPair> pairs;
  for (auto& p : pairs_argument(pairs_arg, arg)) pairs.push_back({std::move(p.a), std::move(p.b)});
  return pairs;
}

void bind_models(py::module_& m) {
  py::class_<PyGaussianHmm>(m, "GaussianHmm", R"doc(
A person's motion model, as duet train hmm writes it: a PCA eigenspace of the pose vectors and
a Gaussian HMM (one Gaussian a state) on their coefficients.

Frames: poses are moved to the model's frame ("body": each frame's root on the vertical axis,
facing +Z; "room": as recorded), projected to `dims` coefficients, and the HMM is on those.
Parameters are read-only numpy arrays: transition[i, j] = P(state j at t+1 | state i at t).
)doc")
      .def_static("fit", &fit_gaussian_hmm, py::arg("clips"), py::arg("states"), py::kw_only(),
                  py::arg("frame") = "body", py::arg("energy") = 0.90, py::arg("dims") = py::none(),
                  py::arg("covariance") = "full", py::arg("iterations") = 100,
                  py::arg("tol") = 1e-5, py::arg("seed") = 1, py::arg("threads") = 1,
                  py::arg("fps") = 30.0, py::arg("progress") = py::none(),
                  R"doc(Fits the eigenspace and the HMM on clips, exactly as duet train hmm does.

clips: list of duet.Clip (mm), all with the first clip's point names (matched by name); no NaN
    (Clip.fill_gaps() first). Each is resampled to fps.
states: hidden states. frame: "body" (what the tracker needs) or "room".
energy: keep the fewest PCA dimensions holding this share of the variance, unless dims is set.
covariance: "full" or "diag". iterations, tol: Baum-Welch's cap and its stop (log-likelihood
    gain per frame, nats). seed: every random choice. threads: over clips (0: all cores; the
    result does not change).
progress: None or progress(iteration, max_iterations, log_likelihood), called after each E-step.
The GIL is released while fitting; Ctrl-C raises KeyboardInterrupt after the current iteration.
The same clips read from the same paths, with the same options, give the file duet train hmm
writes, byte for byte.)doc")
      .def_static(
          "load",
          [](const py::object& path) {
            const std::string p =
                py::module_::import("os").attr("fspath")(path).cast<std::string>();
            PyGaussianHmm out;
            py::gil_scoped_release release;
            out.model = load_motion_model(p);
            return out;
          },
          py::arg("path"),
          "Reads a model file of kind hmm (duet train hmm). duet.ParseError names the file and "
          "what is wrong (a wrong kind, a checksum mismatch).")
      .def(
          "save",
          [](const PyGaussianHmm& self, const py::object& path) {
            const std::string p =
                py::module_::import("os").attr("fspath")(path).cast<std::string>();
            py::gil_scoped_release release;
            save_motion_model(p, self.model);
          },
          py::arg("path"), "Writes the model file duet train hmm writes (atomically).")
      .def(
          "score",
          [](const PyGaussianHmm& self, const py::object& clip, bool per_frame) -> py::object {
            const Eigen::MatrixXd reduced = reduced_frames(self.model, clip);
            ForwardBackwardResult result;
            {
              py::gil_scoped_release release;
              result = self.model.hmm.posteriors(reduced);
            }
            if (!per_frame) return py::float_(result.log_likelihood);
            return py::array_t<double>(result.step_log_likelihood.size(),
                                       result.step_log_likelihood.data());
          },
          py::arg("clip"), py::arg("per_frame") = false,
          R"doc(log P(clip | model), natural log, as duet score reports it.

clip: a duet.Clip with the model's points (any order, matched by name; resampled to the model's
    fps), or a (frames, points, 3) array in mm of the model's points in order at its fps.
per_frame: return the (frames,) array of log P(o_t | o_1..o_{t-1}) instead (it sums to the total).)doc")
      .def(
          "decode",
          [](const PyGaussianHmm& self, const py::object& clip) {
            const Eigen::MatrixXd reduced = reduced_frames(self.model, clip);
            ViterbiPath path;
            {
              py::gil_scoped_release release;
              path = self.model.hmm.viterbi(reduced);
            }
            py::array_t<int> states(path.states.size(), path.states.data());
            return py::make_tuple(path.log_score, states);
          },
          py::arg("clip"),
          "The Viterbi path: (log_score, states), states a (frames,) int array of 0-based state "
          "indices (hmmlearn's order). clip as for score().")
      .def(
          "posteriors",
          [](const PyGaussianHmm& self, const py::object& clip) {
            const Eigen::MatrixXd reduced = reduced_frames(self.model, clip);
            const ForwardBackwardResult result = self.model.hmm.posteriors(reduced);
            return py::array_t<double>(
                py::array::ShapeContainer{result.gamma.rows(), result.gamma.cols()},
                py::array::StridesContainer{
                    static_cast<py::ssize_t>(sizeof(double)),
                    static_cast<py::ssize_t>(sizeof(double)) * result.gamma.rows()},
                result.gamma.data());
          },
          py::arg("clip"),
          "gamma[t, i] = P(state i at frame t | clip): (frames, states), rows sum to 1.")
      .def(
          "project",
          [](const PyGaussianHmm& self, const py::object& clip) {
            const Eigen::MatrixXd reduced = reduced_frames(self.model, clip);
            return py::array_t<double>(
                py::array::ShapeContainer{reduced.rows(), reduced.cols()},
                py::array::StridesContainer{
                    static_cast<py::ssize_t>(sizeof(double)),
                    static_cast<py::ssize_t>(sizeof(double)) * reduced.rows()},
                reduced.data());
          },
          py::arg("clip"),
          "The clip's PCA coefficients in the model's frame: (frames, dims), what the HMM sees.")
      .def_property_readonly(
          "states", [](const PyGaussianHmm& s) { return s.model.hmm.states(); },
          "Number of hidden states n.")
      .def_property_readonly(
          "dims", [](const PyGaussianHmm& s) { return s.model.hmm.dims(); },
          "PCA dimensions k the HMM is on.")
      .def_property_readonly(
          "point_names", [](const PyGaussianHmm& s) { return s.model.points; },
          "The model's points, in pose-vector order.")
      .def_property_readonly(
          "fps", [](const PyGaussianHmm& s) { return s.model.fps; },
          "Frame rate the model was trained at.")
      .def_property_readonly(
          "frame", [](const PyGaussianHmm& s) { return to_string(s.model.frame); },
          "\"body\" or \"room\".")
      .def_property_readonly(
          "covariance",
          [](const PyGaussianHmm& s) {
            return covariance_name(s.model.hmm.emission().covariance_type());
          },
          "\"full\" or \"diag\".")
      .def_property_readonly(
          "initial",
          [](py::object self) {
            return vector_view(self.cast<PyGaussianHmm&>().model.hmm.initial(), self);
          },
          "pi: (states,) initial state probabilities.")
      .def_property_readonly(
          "transition",
          [](py::object self) {
            return matrix_view(self.cast<PyGaussianHmm&>().model.hmm.transition(), self);
          },
          "A: (states, states), A[i, j] = P(j at t+1 | i at t); rows sum to 1.")
      .def_property_readonly(
          "means", [](const PyGaussianHmm& s) { return means_array(s.model.hmm.emission()); },
          "(states, dims): each state's Gaussian mean, in PCA coefficients.")
      .def_property_readonly(
          "covariances",
          [](const PyGaussianHmm& s) { return covariances_array(s.model.hmm.emission()); },
          "(states, dims, dims): each state's covariance (diagonal ones as full matrices).")
      .def_property_readonly(
          "pca_mean",
          [](py::object self) {
            return vector_view(self.cast<PyGaussianHmm&>().model.eigenspace.mean(), self);
          },
          "mu: (3 * points,) mean pose vector, mm, in the model's frame.")
      .def_property_readonly(
          "pca_basis",
          [](py::object self) {
            return matrix_view(self.cast<PyGaussianHmm&>().model.eigenspace.basis(), self);
          },
          "U: (3 * points, dims), orthonormal columns; a pose is pca_mean + pca_basis @ y.")
      .def_property_readonly(
          "pca_eigenvalues",
          [](py::object self) {
            return vector_view(self.cast<PyGaussianHmm&>().model.eigenspace.eigenvalues(), self);
          },
          "Every covariance eigenvalue (mm^2, descending), not only the kept ones.")
      .def_property_readonly(
          "training", [](const PyGaussianHmm& s) { return json_to_python(s.model.training); },
          "The record of how the model was trained (inputs, frames, history, seed), as a dict.")
      .def_property_readonly(
          "report", [](const PyGaussianHmm& s) { return report_dict(s.report); },
          "What the last fit did: log_likelihood history, iterations, converged, events.")
      .def("__repr__", [](const PyGaussianHmm& s) {
        return fmt::format("<duet.GaussianHmm {} states on {} PCA dims of {} points, {} frame>",
                           s.model.hmm.states(), s.model.hmm.dims(), s.model.points.size(),
                           to_string(s.model.frame));
      });
}

}  // namespace duet::python
