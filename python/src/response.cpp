// duet.DualModel (the character's response model of `duet train dual`), its batch and streaming
// responses, and evaluate_response (the numbers of `duet eval respond --json`).
#include "duet/decode/response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "duet/decode/evaluation.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "models.hpp"

namespace duet::python {
namespace {

std::string path_string(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

void warn(const std::string& message) {
  py::module_::import("warnings")
      .attr("warn")(message, py::module_::import("duet._duet").attr("DuetWarning"), 1);
}

// The keywords of a response (None: the model's recorded setting, as `duet respond`), applied
// onto `base`: the library's spelling of overrides, with `smooth` as Python passes it ("model":
// the recorded weights; None: no smoothing; "1,2,1" or "none" as on the command line; a
// sequence: the weights).
struct ResponseKeywords {
  ResponseOverrideText text;
  py::object smooth = py::str("model");
};

ResponseOptions response_options(const ResponseKeywords& k, ResponseOptions options) {
  ResponseOverrideText text = k.text;
  if (py::isinstance<py::str>(k.smooth) && k.smooth.cast<std::string>() != "model")
    text.smoothing = k.smooth.cast<std::string>();
  std::vector<std::string> problems;
  ResponseOverrides o = parse_response_overrides(text, problems);
  if (!problems.empty()) throw py::value_error(fmt::format("{}", fmt::join(problems, "; ")));
  if (k.smooth.is_none()) {
    o.smoothing_weights = std::vector<double>{1.0};
  } else if (!py::isinstance<py::str>(k.smooth)) {
    o.smoothing_weights = k.smooth.cast<std::vector<double>>();
  }
  return with_overrides(std::move(options), o);
}

// A's clip for a response, as `duet respond` prepares its input: the model's A points in order,
// no NaN, resampled to the model's rate (with a warning).
MotionClip response_input(const DualHmm& model, py::handle a_arg) {
  const auto& parts = model.parts();
  MotionClip a = with_points(clip_argument(a_arg, "a", &parts.point_names_a, parts.fps),
                             parts.point_names_a, "a");
  if (a.frames() == 0) throw py::value_error("a: has no frames");
  require_finite(a, "a");
  if (std::abs(a.fps - parts.fps) > 1e-6 * parts.fps) {
    warn(fmt::format("a: {} fps resampled to the model's {} fps", a.fps, parts.fps));
    a = resample(a, parts.fps);
  }
  a.fps = parts.fps;
  return a;
}

py::array_t<double> frame_pose(const GeneratedFrame& f) {
  const Eigen::Index points = f.pose_mm.size() / 3;
  py::array_t<double> out({points, Eigen::Index{3}});
  auto o = out.mutable_unchecked<2>();
  for (Eigen::Index p = 0; p < points; ++p)
    for (Eigen::Index c = 0; c < 3; ++c) o(p, c) = f.pose_mm(3 * p + c);
  return out;
}

struct PyStream {
  py::object owner;  // the DualModel, kept alive while the stream lives
  std::unique_ptr<ResponseStream> stream;
  Eigen::Index points_a = 0;
};

py::object parse_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::object evaluate_response(const py::object& train, const py::object& test,
                             const ResponseChoiceOptions& choice, const ResponseKeywords& keywords,
                             int cap, py::object progress) {
  if (cap < 0) throw py::value_error(fmt::format("cap: must be ≥ 0, got {}", cap));
  std::vector<int> unused;
  std::vector<NamedPair> tests = named_pairs(test, "test", unused);
  const PyDualModel* model = nullptr;
  PyDualModel trained;
  std::optional<std::size_t> training_pairs_count;
  if (py::isinstance<PyDualModel>(train)) {
    model = &train.cast<const PyDualModel&>();
  } else {
    std::vector<int> groups;
    const std::vector<NamedPair> pairs = named_pairs(train, "train", groups);
    training_pairs_count = pairs.size();
    trained = fit_dual(pairs, groups, choice, std::move(progress));
    model = &trained;
  }
  const ResponseOptions base = response_options(keywords, recorded_response_options(model->model));
  const std::vector<DecoderSetting> settings = evaluation_settings(base, cap);
  std::vector<PairEvaluation> results;
  {
    py::gil_scoped_release release;
    for (const NamedPair& t : tests) {
      results.push_back(evaluate_pair(model->model, t, settings));
      py::gil_scoped_acquire gil;  // Ctrl-C between test pairs
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }
  // The document of `duet eval respond --json`, from the same library call.
  return parse_json(evaluation_json(model->model, results, base, training_pairs_count));
}

#define DUET_RESPONSE_ARGS                                                   \
  py::arg("decoder") = py::none(), py::arg("window") = py::none(),           \
  py::arg("window_start") = py::none(), py::arg("latency_cap") = py::none(), \
  py::arg("synthesis") = py::none(), py::arg("neighbours") = py::none(),     \
  py::arg("lag_frames") = py::none(), py::arg("within_state") = py::none(),  \
  py::arg("trellis") = py::none(), py::arg("trellis_weight") = py::none(),   \
  py::arg("smooth") = "model", py::arg("causal_smooth") = false

#define DUET_RESPONSE_PARAMS                                                                       \
  std::optional<std::string> decoder, std::optional<int> window,                                   \
      std::optional<std::string> window_start, std::optional<int> latency_cap,                     \
      std::optional<std::string> synthesis, std::optional<int> neighbours,                         \
      std::optional<int> lag_frames, std::optional<bool> within_state,                             \
      std::optional<std::string> trellis, std::optional<double> trellis_weight, py::object smooth, \
      bool causal_smooth

#define DUET_RESPONSE_KEYWORDS                                                    \
  ResponseKeywords {                                                              \
    ResponseOverrideText{decoder,   window,         window_start, latency_cap,    \
                         synthesis, neighbours,     lag_frames,   within_state,   \
                         trellis,   trellis_weight, std::nullopt, causal_smooth}, \
        std::move(smooth)                                                         \
  }

#define DUET_FIT_ARGS                                                                         \
  py::arg("frame") = py::none(), py::arg("covariance") = py::none(),                          \
  py::arg("energy") = py::none(), py::arg("dims") = py::none(),                               \
  py::arg("separate_eigenspaces") = false, py::arg("heading_frames") = py::none(),            \
  py::arg("transition_floor") = 0.0, py::arg("iterations") = 50, py::arg("tol") = 1e-5,       \
  py::arg("seed") = 1, py::arg("synthesis") = py::none(), py::arg("neighbours") = py::none(), \
  py::arg("lag") = py::none(), py::arg("turned_copies") = "missing", py::arg("threads") = 0

#define DUET_FIT_PARAMS                                                                      \
  std::optional<int> states, std::optional<std::string> frame,                               \
      std::optional<std::string> covariance, std::optional<double> energy,                   \
      std::optional<int> dims, bool separate_eigenspaces, std::optional<int> heading_frames, \
      double transition_floor, int iterations, double tolerance, std::uint64_t seed,         \
      std::optional<std::string> synthesis, std::optional<int> neighbours,                   \
      std::optional<double> lag, const std::string &turned_copies, int threads

#define DUET_FIT_CHOICE                                                                         \
  choice_options(states, frame, covariance, energy, dims, separate_eigenspaces, heading_frames, \
                 transition_floor, iterations, tolerance, seed, synthesis, neighbours, lag,     \
                 turned_copies, threads)

constexpr const char* kResponseOptionsDoc = R"doc(
Options (None: the model's recorded setting, as duet respond; each one given overrides it):
decoder: "online" (exact Viterbi states as soon as every surviving path agrees), "windowed"
    (a window of `window` frames: latency window - 2 frames) or "standard" (the whole input first).
window: the windowed decoder's T (>= 2). window_start: "prior" (frame 0 from the model's pi) or
    "middle" (state (n+1)/2, the thesis). latency_cap: online only: decide a frame at most this
    many frames late (None: never forced).
synthesis: "neighbours" (mean of B over the `neighbours` training frames nearest to A's full
    pose; lag_frames: compare A's pose that many frames earlier too; within_state: search the
    decoded state's frames only), "trellis" (the thesis) or "blend" (their mean).
trellis: "dp" (shortest path over training frames) or "thesis"; trellis_weight: dp's smoothness
    weight w >= 0. smooth: moving-average weights, a sequence or text as "1,2,3,2,1" ("model": the
    model's; None or "none": no smoothing);
    causal_smooth: past frames only (no look-ahead).)doc";

}  // namespace

void bind_response(py::module_& m) {
  py::class_<GeneratedFrame>(m, "GeneratedFrame", "One generated frame of B from a stream.")
      .def_readonly("frame", &GeneratedFrame::frame, "Index of the input frame it answers.")
      .def_property_readonly("pose", &frame_pose,
                             "(points_b, 3) float64: B's pose in mm, in the input's room frame.")
      .def_readonly("state", &GeneratedFrame::state, "The decoded state.")
      .def_readonly("training_frame", &GeneratedFrame::training_frame,
                    "The training frame the trellis chose (row of the model's training frames).")
      .def_readonly("latency_frames", &GeneratedFrame::latency_frames,
                    "Input frames after `frame` that had arrived when it came out.")
      .def("__repr__", [](const GeneratedFrame& f) {
        return fmt::format("<duet.GeneratedFrame {} state {} latency {}>", f.frame, f.state,
                           f.latency_frames);
      });

  py::class_<PyStream>(m, "ResponseStream", R"doc(
A's poses in one at a time, B's out as soon as the decoder has decided them (DualModel.stream()).
Frames come out once each, in order; finish() gives the rest. Pushing every frame of a clip and
then finishing gives exactly DualModel.respond's poses.)doc")
      .def(
          "push",
          [](PyStream& s, const py::object& frame) {
            const py::array given = py::module_::import("numpy").attr("asarray")(frame);
            const auto array = float_array(given, "frame", given.ndim() == 1 ? 1 : 2);
            Eigen::VectorXd pose(3 * s.points_a);
            if (array.ndim() == 1) {
              if (array.shape(0) != 3 * s.points_a)
                throw py::value_error(fmt::format(
                    "frame: expected shape ({}, 3) or ({},) (mm, the model's A points), got ({},)",
                    s.points_a, 3 * s.points_a, array.shape(0)));
              for (Eigen::Index i = 0; i < pose.size(); ++i) pose(i) = array.at(i);
            } else {
              if (array.shape(0) != s.points_a || array.shape(1) != 3)
                throw py::value_error(fmt::format(
                    "frame: expected shape ({}, 3) (mm, the model's A points), got ({}, {})",
                    s.points_a, array.shape(0), array.shape(1)));
              for (Eigen::Index p = 0; p < s.points_a; ++p)
                for (Eigen::Index c = 0; c < 3; ++c) pose(3 * p + c) = array.at(p, c);
            }
            if (!pose.allFinite())
              throw py::value_error(fmt::format("frame: frame {} has a NaN or infinite coordinate",
                                                s.stream->frames_pushed()));
            py::gil_scoped_release release;
            return s.stream->push(pose);
          },
          py::arg("frame"),
          "Pushes one A pose ((points_a, 3) or (3 * points_a,) float, mm, room frame, the model's "
          "A points in order, at the model's fps); returns the list of duet.GeneratedFrame now "
          "decided (possibly empty).")
      .def(
          "finish",
          [](PyStream& s) {
            py::gil_scoped_release release;
            return s.stream->finish();
          },
          "Ends the input; returns the frames still undecided.")
      .def_property_readonly("frames_pushed",
                             [](const PyStream& s) { return s.stream->frames_pushed(); });

  py::class_<PyDualModel>(m, "DualModel", R"doc(
The character's response model (duet train dual): a dual-input HMM of time-aligned pairs (A, B)
that, given A's poses, generates B's. A and B share the states, pi and the transitions; each has
its own Gaussians in its PCA coefficients. Poses are in mm; the model works in the room frame or
in A's body frame ("relative") and maps its outputs back to the room.)doc")
      .def_static(
          "fit",
          [](const py::object& pairs, DUET_FIT_PARAMS, py::object progress) {
            const ResponseChoiceOptions options = DUET_FIT_CHOICE;
            std::vector<int> groups;
            const std::vector<NamedPair> named = named_pairs(pairs, "pairs", groups);
            // As `duet train dual --pair`: every pair its own group.
            for (std::size_t i = 0; i < groups.size(); ++i) groups[i] = static_cast<int>(i);
            PyDualModel out = fit_dual(named, groups, options, std::move(progress));
            for (const auto& e : out.report.baum_welch.events) warn(e);
            for (const auto& w : out.report.warnings) warn(w);
            return out;
          },
          py::arg("pairs"), py::arg("states") = py::none(), py::kw_only(), DUET_FIT_ARGS,
          py::arg("progress") = py::none(),
          R"doc(Fits the response model on pairs, as duet train dual does with the same options.

pairs: list of (a, b) tuples of duet.Clip (or read_hhi's dicts): time-aligned, the same frame
    count and fps within a pair, the same point names for every A and for every B, no NaN.
Every option left None is chosen by inner validation on the pairs alone (each pair held out in
turn; the median of the held-out errors decides), as duet train dual does without flags; the
choice and every candidate's score are recorded in the model (`selection`, `response`).
states: hidden states N (chosen among 8 and 16). frame: "room" or "relative" (B in A's body
    frame at each frame; heading_frames: A's heading averaged over this many frames, causal).
covariance: "full" or "diag" (default diag). energy / dims: PCA dimensions kept (default 7).
synthesis: "neighbours", "trellis" or "blend"; neighbours: k of the neighbour mean (chosen
    among 1, 5, 20, 80); lag: seconds of A's earlier pose compared too (chosen among 0 and 1).
separate_eigenspaces: one eigenspace for A and one for B instead of one pooled.
turned_copies: room frame: also train on the pairs turned half a circle about their midpoint, so
    a person on the other side of the room is answered from there: "missing" (where no training
    pair stands that way), "all" or "none".
transition_floor: least transition probability after each EM step. iterations, tol, seed:
    Baum-Welch's cap, stop (nats per frame) and seed. threads: of the inner validation (0: all
    cores; the choice does not depend on it).
progress: None or progress(done, total) after each inner training.
The GIL is released while fitting; Ctrl-C raises KeyboardInterrupt after the current training.)doc")
      .def_static(
          "load",
          [](const py::object& path) {
            const std::string p = path_string(path);
            PyDualModel out;
            py::gil_scoped_release release;
            out.model = DualHmm::load(p);
            return out;
          },
          py::arg("path"), "Reads a model file of kind dual (duet train dual).")
      .def(
          "save",
          [](const PyDualModel& self, const py::object& path) {
            const std::string p = path_string(path);
            py::gil_scoped_release release;
            self.model.save(p);
          },
          py::arg("path"), "Writes the model file duet train dual writes (atomically).")
      .def(
          "respond",
          [](const PyDualModel& self, const py::object& a, DUET_RESPONSE_PARAMS,
             bool return_details) -> py::object {
            const ResponseOptions options =
                response_options(DUET_RESPONSE_KEYWORDS, recorded_response_options(self.model));
            const MotionClip input = response_input(self.model, a);
            ResponseResult result;
            {
              py::gil_scoped_release release;
              result = respond(self.model, input, options);
            }
            py::object clip = py::cast(Clip{std::move(result.b), ""});
            if (!return_details) return clip;
            py::dict details;
            details["states"] = py::array_t<int>(static_cast<py::ssize_t>(result.states.size()),
                                                 result.states.data());
            details["training_frames"] =
                py::array_t<Eigen::Index>(static_cast<py::ssize_t>(result.training_frames.size()),
                                          result.training_frames.data());
            details["latency_frames"] =
                py::array_t<Eigen::Index>(static_cast<py::ssize_t>(result.latency_frames.size()),
                                          result.latency_frames.data());
            return py::make_tuple(clip, details);
          },
          py::arg("a"), py::kw_only(), DUET_RESPONSE_ARGS, py::arg("return_details") = false,
          (std::string(R"doc(B's response to the whole of A, as duet respond writes it.

a: person A: a duet.Clip with the model's A points (any order, matched by name; resampled to
    the model's fps), or a (frames, points_a, 3) float array in mm of the model's A points in
    order at the model's fps. Room frame; no NaN.
Returns a duet.Clip of B: (frames, points_b, 3) mm, in A's room frame, the model's B point
names, the model's fps. return_details=True returns (clip, {"states", "training_frames",
"latency_frames"}) with one int per frame.)doc") +
           kResponseOptionsDoc)
              .c_str())
      .def(
          "stream",
          [](py::object self, DUET_RESPONSE_PARAMS) {
            const PyDualModel& model = self.cast<const PyDualModel&>();
            const ResponseOptions options =
                response_options(DUET_RESPONSE_KEYWORDS, recorded_response_options(model.model));
            PyStream s;
            s.owner = self;
            s.stream = std::make_unique<ResponseStream>(model.model, options);
            s.points_a = static_cast<Eigen::Index>(model.model.parts().point_names_a.size());
            return s;
          },
          py::kw_only(), DUET_RESPONSE_ARGS,
          (std::string("A streaming response: push(frame) one A pose at a time.\n") +
           kResponseOptionsDoc)
              .c_str())
      .def_property_readonly(
          "states", [](const PyDualModel& s) { return s.model.states(); }, "Hidden states N.")
      .def_property_readonly(
          "dims_a", [](const PyDualModel& s) { return s.model.dims_a(); }, "A's PCA dimensions.")
      .def_property_readonly(
          "dims_b", [](const PyDualModel& s) { return s.model.dims_b(); }, "B's PCA dimensions.")
      .def_property_readonly(
          "frame", [](const PyDualModel& s) { return response_frame_name(s.model.parts().frame); },
          "\"room\" or \"relative\".")
      .def_property_readonly(
          "selection", [](const PyDualModel& s) { return parse_json(s.model.parts().selection); },
          "The choice that trained the model (chosen, every candidate's inner error in mm, "
          "folds) as a dict, or None for a model that recorded none.")
      .def_property_readonly(
          "response", [](const PyDualModel& s) { return parse_json(s.model.parts().response); },
          "The recorded response settings respond() and stream() start from, as a dict (None: "
          "the thesis's trellis).")
      .def_property_readonly(
          "fps", [](const PyDualModel& s) { return s.model.parts().fps; },
          "Frame rate of the training pairs.")
      .def_property_readonly(
          "point_names_a", [](const PyDualModel& s) { return s.model.parts().point_names_a; },
          "A's points, in the order respond() and push() expect.")
      .def_property_readonly(
          "point_names_b", [](const PyDualModel& s) { return s.model.parts().point_names_b; },
          "B's points, in the order of generated poses.")
      .def_property_readonly(
          "initial",
          [](py::object self) {
            return vector_view(self.cast<PyDualModel&>().model.parts().initial, self);
          },
          "pi: (states,) initial state probabilities.")
      .def_property_readonly(
          "transition",
          [](py::object self) {
            return matrix_view(self.cast<PyDualModel&>().model.parts().transition, self);
          },
          "A: (states, states), transition[i, j] = P(j at t+1 | i at t).")
      .def_property_readonly(
          "mean_b_pose",
          [](py::object self) {
            return vector_view(self.cast<PyDualModel&>().model.parts().mean_b_pose, self);
          },
          "(3 * points_b,) B's mean training pose, mm, model frame.")
      .def_property_readonly(
          "training_b",
          [](py::object self) {
            return matrix_view(self.cast<PyDualModel&>().model.parts().b_frames, self);
          },
          "(training frames, 3 * points_b): B's training poses, mm, model frame. The first\n"
          "recorded_frames rows are the recorded pairs', the rest their turned copies.")
      .def_property_readonly(
          "recorded_frames", [](const PyDualModel& s) { return s.model.parts().recorded_frames; },
          "Training frames of the recorded pairs (the rest of training_b are turned copies:\n"
          "the pairs turned half a circle about their midpoint, see DualModel.fit).")
      .def_property_readonly(
          "report",
          [](const PyDualModel& s) {
            py::dict d;
            d["log_likelihood"] = s.model.parts().initial.size() > 0 && s.trained
                                      ? py::cast(s.report.baum_welch.log_likelihood)
                                      : py::cast(std::vector<double>{});
            d["iterations"] = s.report.baum_welch.iterations;
            d["converged"] = s.report.baum_welch.converged;
            d["events"] = s.report.baum_welch.events;
            d["warnings"] = s.report.warnings;
            return d;
          },
          "What the fit did (empty for a loaded model).")
      .def("__repr__", [](const PyDualModel& s) {
        return fmt::format("<duet.DualModel {} states, {}+{} PCA dims, {} frame>", s.model.states(),
                           s.model.dims_a(), s.model.dims_b(),
                           response_frame_name(s.model.parts().frame));
      });

  m.def(
      "evaluate_response",
      [](const py::object& train, const py::object& test, DUET_FIT_PARAMS,
         std::optional<int> window, std::optional<std::string> window_start,
         std::optional<std::string> trellis, std::optional<double> trellis_weight,
         py::object smooth, bool causal_smooth, int cap, py::object progress) {
        const ResponseChoiceOptions choice = DUET_FIT_CHOICE;
        ResponseKeywords k;
        k.text.window = window;
        k.text.window_start = window_start;
        k.text.trellis = trellis;
        k.text.trellis_weight = trellis_weight;
        k.text.causal_smoothing = causal_smooth;
        k.smooth = std::move(smooth);
        return evaluate_response(train, test, choice, k, cap, std::move(progress));
      },
      py::arg("train"), py::arg("test"), py::kw_only(), py::arg("states") = py::none(),
      DUET_FIT_ARGS, py::arg("window") = py::none(), py::arg("window_start") = py::none(),
      py::arg("trellis") = py::none(), py::arg("trellis_weight") = py::none(),
      py::arg("smooth") = "model", py::arg("causal_smooth") = false, py::arg("cap") = 2,
      py::arg("progress") = py::none(),
      R"doc(Held-out accuracy of the response: the numbers of duet eval respond --json, as a dict.

train: a fitted duet.DualModel, or training pairs (as DualModel.fit's) to fit one on as
    duet eval respond does: the keywords left None are chosen on the training pairs alone
    (read_hhi's dicts grouped by pair of people, as eval respond --hhi; other pairs one group
    each, as --train-pair). The response keywords override the model's recorded settings.
test: held-out pairs (a, b): B is generated from A with every decoder (standard, windowed,
    online, online capped at `cap` frames) and compared with the true B.
Returns {"model", "response", "test_pairs", "selection", "mean_error_mm", "error_split",
"online_path_equals_offline"}: errors in mm (mean over B's points of the Euclidean distance),
per test pair per decoder with per-frame curves and their split (placement, pose, lag, jumps),
beside the mean-pose, nearest-neighbour and k-nearest-mean baselines. A model passed in has
"training_pairs" None.)doc");
}

}  // namespace duet::python
