// `duet score --model M --input FILE…`: each input's total and per-frame log-likelihood under a
// trained HMM model and its Viterbi state path.
#include <fmt/format.h>

#include <memory>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/error.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "duet/model/motion_model.hpp"
#include "train.hpp"

namespace duet::cli {
namespace {

struct ScoreArgs {
  std::string model;
  std::vector<std::string> inputs;
  FirstFrameFlags first;
  bool json = false;
  MotionReadFlags read;
};

void run(const ScoreArgs& a) {
  std::vector<std::string> problems;
  a.first.to_options(std::nullopt, problems);
  if (!problems.empty()) throw InvalidArgument(fmt::format("{}", fmt::join(problems, "; ")));
  const MotionModel model = load_motion_model(a.model);
  const auto& names = model.points;
  const double fps = model.fps;
  const Eigenspace& space = model.eigenspace;
  const GaussianHmm& hmm = model.hmm;

  nlohmann::json results = nlohmann::json::array();
  for (const std::string& path : a.inputs) {
    MotionClip clip = read_clip_for_model(path, a.read, fps, a.first);
    clip.positions_mm = columns_for_points(clip, names, path);
    clip.point_names = names;
    const Eigen::MatrixXd reduced = space.project_frames(poses_in_frame(clip, model.frame));
    const ForwardBackwardResult forward = hmm.posteriors(reduced);
    const ViterbiPath path_states = hmm.viterbi(reduced);
    const double frames = static_cast<double>(reduced.rows());
    results.push_back(
        {{"file", path},
         {"frames", reduced.rows()},
         {"log_likelihood", forward.log_likelihood},
         {"mean_log_likelihood_per_frame", forward.log_likelihood / frames},
         {"frame_log_likelihood", vector_to_json(forward.step_log_likelihood)},
         {"viterbi",
          {{"log_score", path_states.log_score},
           {"states", std::vector<int>(path_states.states.data(),
                                       path_states.states.data() + path_states.states.size())}}}});
  }
  if (a.json) {
    print_json({{"model", a.model}, {"fps", fps}, {"inputs", results}});
    return;
  }
  for (const auto& r : results) {
    fmt::print("{}: {} frames, log-likelihood {:.6g} ({:.4g} a frame), Viterbi log score {:.6g}\n",
               r["file"].get<std::string>(), r["frames"].get<long>(),
               r["log_likelihood"].get<double>(), r["mean_log_likelihood_per_frame"].get<double>(),
               r["viterbi"]["log_score"].get<double>());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ScoreArgs>();
  auto* command =
      root.add_subcommand("score", "Log-likelihood and Viterbi path of motion under a model");
  command->add_option("--model", args->model, "model file (duet train hmm)")->required();
  command->add_option("--input", args->inputs, "motion files to score")->required();
  command->add_flag("--json", args->json, "print per-frame values and paths as JSON");
  add_first_frame_flags(command, args->first);
  add_motion_read_flags(command, args->read);
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(45, score, setup);

}  // namespace duet::cli
