// `duet data fetch [--from SOURCE] [--out DIR] TRIAL…`: gets public CMU trials (e.g. 18_01) and
// lays them out as DIR/cmu/<files>, the layout DUET_DATA expects (issue #2).
//
// SOURCE is a local folder, a file:// URL, or an http(s) base URL (default mocap.cs.cmu.edu's
// subjects/ tree, which holds the original ASF/AMC). From a folder duet takes <trial>.bvh if
// present (the MotionBuilder-friendly BVH conversion), else <trial>.amc with <subject>.asf.
// Every file is checked against duet's built-in SHA-256 list where it has one, and against a
// SHA256SUMS file in the source where there is one; DIR/cmu/SHA256SUMS records what was fetched.
// Downloads use the system's curl (no HTTP library is linked for this one command).
#include <fmt/format.h>
#include <openssl/evp.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

extern char** environ;

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

// SHA-256 of files whose content duet knows (the BVH conversion in the test data set).
const std::map<std::string, std::string>& known_checksums() {
  static const std::map<std::string, std::string> table = {
      {"18_01.bvh", "08a783b18cb63314cefe5ea1d953377d0f02de718de4148067a8febd756bdabf"},
      {"19_01.bvh", "24770906878edfc86d17417360fa9e22edbf2aa1bc926f19dde1848f0c130304"},
      {"22_14.bvh", "a31d5d059b5c1a4ebeb33d400dac956dc07ae81c25aaea892a2c0297b4415845"},
      {"23_14.bvh", "413f8879aeb5d8cb52529407f542f2945caecc3b5a676a60a9ef44597e86fcdc"},
  };
  return table;
}

constexpr const char* kDefaultSource = "http://mocap.cs.cmu.edu/subjects";

struct FetchArgs {
  std::vector<std::string> trials;
  std::string source = kDefaultSource;
  std::string out;
  bool json = false;
};

std::string sha256_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot read", path.string()));
  EVP_MD_CTX* context = EVP_MD_CTX_new();
  EVP_DigestInit_ex(context, EVP_sha256(), nullptr);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    EVP_DigestUpdate(context, buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context, digest, &length);
  EVP_MD_CTX_free(context);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

bool is_url(const std::string& source) {
  return source.rfind("http://", 0) == 0 || source.rfind("https://", 0) == 0;
}

fs::path local_source(const std::string& source) {
  if (source.rfind("file://", 0) == 0) return source.substr(7);
  return source;
}

// Runs curl without a shell; true on success.
bool download(const std::string& url, const fs::path& target) {
  std::vector<std::string> argv_strings = {"curl", "-fsSL",         "--retry", "2",
                                           "-o",   target.string(), url};
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "curl", nullptr, nullptr, argv.data(), environ) != 0) {
    throw IoError("data fetch: cannot run curl (install Debian's curl package)");
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::map<std::string, std::string> read_sums(const fs::path& path) {
  std::map<std::string, std::string> sums;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string hash, name;
    if (fields >> hash >> name) sums[fs::path(name).filename().string()] = hash;
  }
  return sums;
}

struct Fetched {
  std::string name;
  std::string sha256;
  std::string verified_by;  // "duet", "source SHA256SUMS", or "" (nothing to check against)
};

// Brings one file into `folder` (atomically); throws on a checksum mismatch.
std::optional<Fetched> fetch_file(const FetchArgs& args, const std::string& subject,
                                  const std::string& name, const fs::path& folder) {
  const fs::path target = folder / name;
  AtomicOutputPath out(target);
  if (is_url(args.source)) {
    if (!download(fmt::format("{}/{}/{}", args.source, subject, name), out.temporary())) {
      return std::nullopt;
    }
  } else {
    const fs::path source = local_source(args.source);
    fs::path from = source / name;
    if (!fs::exists(from)) from = source / subject / name;
    if (!fs::exists(from)) return std::nullopt;
    fs::copy_file(from, out.temporary(), fs::copy_options::overwrite_existing);
  }
  Fetched fetched{name, sha256_file(out.temporary()), ""};
  std::map<std::string, std::string> expected;
  if (!is_url(args.source)) expected = read_sums(local_source(args.source) / "SHA256SUMS");
  if (auto it = known_checksums().find(name); it != known_checksums().end()) {
    if (it->second != fetched.sha256) {
      throw IoError(fmt::format("data fetch: {} has SHA-256 {}, expected {}; not installed", name,
                                fetched.sha256, it->second));
    }
    fetched.verified_by = "duet";
  } else if (auto jt = expected.find(name); jt != expected.end()) {
    if (jt->second != fetched.sha256) {
      throw IoError(fmt::format("data fetch: {} has SHA-256 {}, the source's SHA256SUMS says {}",
                                name, fetched.sha256, jt->second));
    }
    fetched.verified_by = "source SHA256SUMS";
  }
  out.commit();
  return fetched;
}

void run(const FetchArgs& args) {
  std::string problems;
  const std::regex trial_pattern("([0-9]{1,3})_([0-9]{1,3})");
  for (const auto& trial : args.trials) {
    if (!std::regex_match(trial, trial_pattern)) {
      problems += fmt::format("; '{}' is not a CMU trial name like 18_01", trial);
    }
  }
  if (!is_url(args.source) && !fs::is_directory(local_source(args.source))) {
    problems += fmt::format("; source '{}' is neither an http(s) URL nor a folder", args.source);
  }
  if (!problems.empty()) throw InvalidArgument("data fetch" + problems);

  fs::path out = args.out;
  if (out.empty()) {
    const char* env = std::getenv("DUET_DATA");
    out = (env != nullptr && *env != '\0') ? fs::path(env) : fs::path("duet-data");
  }
  const fs::path folder = out / "cmu";
  fs::create_directories(folder);

  std::vector<Fetched> fetched;
  for (const auto& trial : args.trials) {
    const std::string subject = trial.substr(0, trial.find('_'));
    if (!is_url(args.source)) {
      if (auto bvh = fetch_file(args, subject, trial + ".bvh", folder)) {
        fetched.push_back(*bvh);
        continue;
      }
    }
    auto amc = fetch_file(args, subject, trial + ".amc", folder);
    if (!amc) {
      throw IoError(
          fmt::format("data fetch: trial {} not found at {} (looked for {}.bvh and "
                      "{}.amc)",
                      trial, args.source, trial, trial));
    }
    fetched.push_back(*amc);
    if (!fs::exists(folder / (subject + ".asf"))) {
      auto asf = fetch_file(args, subject, subject + ".asf", folder);
      if (!asf) {
        throw IoError(fmt::format("data fetch: skeleton {}.asf for trial {} not found at {}",
                                  subject, trial, args.source));
      }
      fetched.push_back(*asf);
    }
  }

  auto sums = read_sums(folder / "SHA256SUMS");
  for (const auto& f : fetched) sums[f.name] = f.sha256;
  write_file_atomically(folder / "SHA256SUMS", [&](std::ostream& stream) {
    for (const auto& [name, hash] : sums) stream << hash << "  " << name << "\n";
  });

  nlohmann::json report = nlohmann::json::array();
  for (const auto& f : fetched) {
    report.push_back(
        {{"file", (folder / f.name).string()},
         {"sha256", f.sha256},
         {"verified_by", f.verified_by.empty() ? nullptr : nlohmann::json(f.verified_by)}});
    if (!args.json) {
      fmt::print("{}  {}\n", (folder / f.name).string(),
                 f.verified_by.empty() ? "no published checksum (recorded in SHA256SUMS)"
                                       : "checksum verified (" + f.verified_by + ")");
    }
  }
  if (args.json) print_json({{"out", out.string()}, {"files", report}});
}

void setup(CLI::App& root) {
  const auto data = root.get_subcommands([](CLI::App* app) { return app->get_name() == "data"; });
  CLI::App* parent =
      data.empty() ? root.add_subcommand("data", "Get and lay out data sets") : data.front();
  parent->require_subcommand(1);
  auto args = std::make_shared<FetchArgs>();
  auto* command = parent->add_subcommand(
      "fetch", "Fetch public CMU trials (e.g. 18_01 19_01) into DIR/cmu, verifying checksums");
  command->add_option("trials", args->trials, "CMU trial names, e.g. 18_01 19_01")->required();
  command->add_option("--from", args->source,
                      "a folder, a file:// URL or an http(s) base URL (default: the CMU "
                      "database's subjects/ tree)");
  command->add_option("--out", args->out,
                      "where to lay the data out (default: $DUET_DATA, else "
                      "./duet-data)");
  command->add_flag("--json", args->json, "print what was fetched as JSON");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(90, data_fetch, setup);

}  // namespace duet::cli
