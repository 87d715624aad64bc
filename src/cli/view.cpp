// `duet view --a A_FILE --b B_FILE [--errors CSV] --out page.html` (docs/cli.md §Pages): one
// self-contained HTML page that plays A (real) and B (generated) in 3D in a browser, with the
// per-frame error curve under it (write_viewer_page). No network is needed to open it.
#include <fmt/format.h>

#include <filesystem>

#include "command.hpp"
#include "common.hpp"
#include "duet/body/body_model.hpp"
#include "duet/io/clip_ops.hpp"
#include "duet/io/error.hpp"
#include "viewer_page.hpp"

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string a;
  std::string b;
  std::string errors;
  std::string out;
  std::string title;
  std::string a_name = "A (real)";
  std::string b_name = "B (generated)";
  std::string a_colour;
  std::string b_colour;
  double fps = 0.0;
  int drop_first = 0;
  bool body = false;
  bool json = false;
  MotionReadFlags read;
};

void validate(const ViewArgs& args, bool fps_given) {
  std::vector<std::string> problems;
  ClipPreparationOptions preparation;
  preparation.drop_first = args.drop_first;
  if (fps_given) preparation.fps = args.fps;
  for (const std::string& p : preparation.problems())
    problems.push_back(with_flag_names(p, {{"drop_first", "--drop-first"}, {"fps", "--fps"}}));
  const fs::path out(args.out);
  if (fs::is_directory(out))
    problems.push_back(fmt::format("--out '{}' is a folder; give the page's file name", args.out));
  else if (out.has_parent_path() && !fs::is_directory(out.parent_path()))
    problems.push_back(
        fmt::format("--out: the folder '{}' does not exist", out.parent_path().string()));
  for (const auto& [option, colour] :
       {std::pair{"--a-colour", &args.a_colour}, std::pair{"--b-colour", &args.b_colour}}) {
    const bool hex = colour->size() == 7 && (*colour)[0] == '#' &&
                     colour->find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos;
    if (!colour->empty() && !hex)
      problems.push_back(fmt::format("{} wants #rrggbb, got '{}'", option, *colour));
  }
  if (!problems.empty()) throw InvalidArgument(fmt::format("view: {}", fmt::join(problems, "; ")));
}

ViewerPerson read_person(const std::string& path, const std::string& name,
                         const std::string& colour, const ViewArgs& args) {
  LoadedMotion loaded = read_motion_reporting(path, args.read);
  ViewerPerson person;
  person.name = name;
  person.colour = colour;
  person.clip = std::move(loaded.clip);
  if (loaded.skeletal) person.skeleton = loaded.skeletal->skeleton;
  if (args.drop_first > 0) {
    if (person.clip.frames() <= args.drop_first)
      throw InvalidArgument(fmt::format("view: {} has {} frames, not more than --drop-first {}",
                                        path, person.clip.frames(), args.drop_first));
    person.clip = slice_frames(person.clip, args.drop_first);
  }
  if (args.body) {
    const auto mapping = find_vertex_mapping(person.clip.point_names);
    if (!mapping)
      throw InvalidArgument(fmt::format(
          "view: --body: no built-in body mapping fits the point names of {} (CMU BVH/ASF, hhi "
          "or body vertices)",
          path));
    person.clip = body_vertices(person.clip, *mapping);
    person.skeleton.reset();
  }
  if (person.clip.frames() == 0) throw InvalidArgument(fmt::format("view: {} has no frames", path));
  return person;
}

void run(const ViewArgs& args, bool fps_given) {
  validate(args, fps_given);
  ViewerScene scene;
  scene.title = args.title.empty() ? fmt::format("{} and {}", fs::path(args.a).filename().string(),
                                                 fs::path(args.b).filename().string())
                                   : args.title;
  scene.fps = fps_given ? args.fps : 0.0;
  scene.people.push_back(read_person(args.a, args.a_name, args.a_colour, args));
  scene.people.push_back(read_person(args.b, args.b_name, args.b_colour, args));
  if (!args.errors.empty()) scene.errors = read_error_series_csv(args.errors);

  const ViewerPageSummary summary = write_viewer_page(args.out, scene);
  for (const auto& note : summary.notes) warn(note);
  for (std::size_t k = 0; k < scene.people.size(); ++k)
    if (summary.bones[k] == 0)
      warn(
          fmt::format("no bones are known for the points of {} (neither body vertices nor a "
                      "skeleton): its points are drawn alone (--body maps known joint sets)",
                      k == 0 ? args.a : args.b));
  if (args.json) {
    nlohmann::json people = nlohmann::json::array();
    for (std::size_t k = 0; k < scene.people.size(); ++k)
      people.push_back({{"name", scene.people[k].name},
                        {"file", k == 0 ? args.a : args.b},
                        {"points", scene.people[k].clip.points()},
                        {"frames", scene.people[k].clip.frames()},
                        {"bones", summary.bones[k]}});
    nlohmann::json errors = nlohmann::json::array();
    for (const auto& series : scene.errors) errors.push_back(series.name);
    print_json({{"out", args.out},
                {"frames", summary.frames},
                {"fps", summary.fps},
                {"people", people},
                {"errors", errors},
                {"notes", summary.notes},
                {"bytes", summary.bytes}});
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ViewArgs>();
  auto* command = root.add_subcommand(
      "view", "Write a self-contained HTML page that plays A and B in 3D with the error curve");
  command->add_option("--a", args->a, "motion of person A, the real one (any format duet reads)")
      ->required();
  command->add_option("--b", args->b, "motion of person B, the generated one")->required();
  command->add_option("--errors", args->errors,
                      "per-frame errors: CSV with a header, one column per series, one row a "
                      "frame (what `duet eval respond --plot` writes)");
  command->add_option("--out", args->out, "the HTML page to write")->required();
  command->add_option("--title", args->title, "title of the page (default: the two file names)");
  auto* fps = command->add_option(
      "--fps", args->fps, "playback rate; a clip at another rate is resampled (default: A's)");
  command->add_option(
      "--drop-first", args->drop_first,
      "drop this many frames from the start of both files (CMU BVH: 1, its T-pose)");
  command->add_flag("--body", args->body,
                    "show the 20 body-model vertices (and the body's bones) instead of the file's "
                    "points");
  command->add_option("--a-name", args->a_name, "A's name in the legend")->capture_default_str();
  command->add_option("--b-name", args->b_name, "B's name in the legend")->capture_default_str();
  command->add_option("--a-colour", args->a_colour, "A's colour, #rrggbb (default blue)");
  command->add_option("--b-colour", args->b_colour, "B's colour, #rrggbb (default orange)");
  command->add_flag("--json", args->json, "print a JSON summary on standard output");
  add_motion_read_flags(command, args->read);
  command->callback([args, fps] { run(*args, fps->count() > 0); });
}

}  // namespace

DUET_REGISTER_COMMAND(80, view, setup);

}  // namespace duet::cli
