// `duet model show M [--json]`: what a model file holds; --json prints every parameter
// (eigenspace, means, covariances, transitions, initial probabilities).
#include <fmt/format.h>

#include <memory>
#include <optional>

#include "command.hpp"
#include "common.hpp"
#include "duet/model/eigenspace.hpp"
#include "duet/model/model_file.hpp"

namespace duet::cli {
namespace {

struct ShowArgs {
  std::string path;
  bool json = false;
};

void run(const ShowArgs& a) {
  const ModelFileContents file = read_model_file(a.path);
  nlohmann::json out = file.body;
  out["format_version"] = file.version;
  out["kind"] = file.kind;
  std::optional<Eigenspace> space;
  if (file.body.contains("eigenspace")) {
    space = Eigenspace::from_json(file.body.at("eigenspace"), a.path);
    out["eigenspace"]["energy_curve"] = vector_to_json(space->energy_curve());
    out["eigenspace"]["dims"] = space->dims();
    out["eigenspace"]["kept_energy"] = space->kept_energy();
  }
  if (a.json) {
    print_json(out);
    return;
  }
  fmt::print("{}: duet model, format version {}, kind {}\n", a.path, file.version, file.kind);
  if (file.body.contains("points")) {
    fmt::print("  points       {}\n", file.body.at("points").size());
  }
  if (file.body.contains("fps")) fmt::print("  fps          {}\n", file.body.at("fps").dump());
  if (space) {
    fmt::print("  eigenspace   {} → {} dimensions ({:.1f} % of the energy)\n", space->input_dims(),
               space->dims(), 100.0 * space->kept_energy());
  }
  if (file.body.contains("hmm")) {
    const auto& hmm = file.body.at("hmm");
    fmt::print("  hmm          {} states, {} dimensions, {} covariance\n", hmm.value("states", 0),
               hmm.value("dims", 0), hmm.value("covariance", std::string("?")));
  }
  if (file.body.contains("training")) {
    const auto& t = file.body.at("training");
    fmt::print("  training     {} frames, {} iterations\n", t.value("frames", 0),
               t.value("iterations", 0));
  }
  if (file.body.contains("frame") && file.body.at("frame").is_string())
    fmt::print("  frame        {}\n", file.body.at("frame").get<std::string>());
  if (file.body.contains("initial") && file.body.at("initial").is_array())
    fmt::print("  states       {}\n", file.body.at("initial").size());
  if (file.body.contains("next_frame") && file.body.at("next_frame").is_array()) {
    const std::size_t frames = file.body.at("next_frame").size();
    fmt::print("  training     {} frames", frames);
    if (file.body.contains("recorded_frames"))
      fmt::print(" ({} recorded, {} of turned copies)", file.body.at("recorded_frames").dump(),
                 frames - file.body.value("recorded_frames", std::size_t{0}));
    fmt::print("\n");
  }
  // A dual model's recorded answer and the choice that made it (older files have neither).
  if (file.body.contains("response")) {
    const auto& r = file.body.at("response");
    const auto& n = r.value("neighbours", nlohmann::json::object());
    fmt::print("  response     {} synthesis", r.value("synthesis", std::string("?")));
    if (r.value("synthesis", std::string()) == "neighbours")
      fmt::print(", {} neighbours{}, lag {} frames", n.value("k", 0),
                 n.value("within_state", false) ? " within the decoded state" : "",
                 n.value("lag_frames", 0));
    fmt::print("; decoder {}\n", r.value("decoder", std::string("?")));
  }
  if (file.body.contains("selection") && file.body.at("selection").is_object()) {
    const auto& s = file.body.at("selection");
    fmt::print("  chosen       {} ({} over {} inner folds, {} candidates)\n",
               s.value("chosen", std::string("?")), s.value("inner_validation", std::string("?")),
               s.value("folds", 0), s.contains("candidates") ? s.at("candidates").size() : 0);
    if (s.contains("candidates")) {
      for (const auto& c : s.at("candidates"))
        fmt::print("    {:<32} {:8.1f} mm\n", c.value("candidate", std::string("?")),
                   c.value("inner_error_mm", 0.0));
    }
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ShowArgs>();
  auto* model = root.add_subcommand("model", "Inspect model files");
  model->require_subcommand(1);
  auto* show = model->add_subcommand("show", "Print what a model file holds");
  show->add_option("model", args->path, "model file")->required();
  show->add_flag("--json", args->json, "print every parameter as JSON");
  show->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(90, model_show, setup);

}  // namespace duet::cli
