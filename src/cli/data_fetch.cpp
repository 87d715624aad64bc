// `duet data fetch [--from SOURCE] [--out DIR] NAME…`: gets the public motion data the demo and
// the tests use and lays it out as DIR/cmu/… and DIR/bandai/…, the layout DUET_DATA expects.
//
// NAME is a CMU trial (18_01), `cmu` (every trial of the two-person subjects 18–23: pairs
// 18/19 × 15, 20/21 × 13, 22/23 × 25, A the even subject; INDEX-subjects-18-23.txt in the data
// set describes them), `bandai` (the Bandai Namco Research takes: dataset 1's 174 and dataset
// 2's 175 walk takes with their labels, README and licence) or `all` (both).
//
// SOURCE, by default, is where the data is published: the MotionBuilder-friendly CMU BVH
// conversion (B. Hahne, 2010) in una-dinosauria/cmu-mocap and the Bandai Namco repository, both
// on GitHub. It may also be a folder or file:// URL laid out like DIR (or holding CMU files flat:
// <trial>.bvh, or <trial>.amc with <subject>.asf), or an http(s) URL laid out like DIR, where a
// trial missing as cmu/<trial>.bvh is looked for as <subject>/<trial>.amc with <subject>.asf
// (the layout of mocap.cs.cmu.edu/subjects, the original ASF/AMC).
//
// Every file duet's table knows (each file of the shared test set, data_fetch_checksums.inc)
// must have that SHA-256; a text file that matches only once its CRLF line ends are LF is
// installed with LF ends (several shared CMU files were made so). Other files are checked
// against a SHA256SUMS of a local source where it lists them. DIR/cmu/SHA256SUMS and
// DIR/bandai/SHA256SUMS record what was fetched. A host that cannot be reached stops the command
// with that message, and folders it made that stayed empty are removed. Downloads use the
// system's curl (no HTTP library is linked for this one command).
#include <fmt/format.h>
#include <openssl/evp.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "duet/io/atomic_file.hpp"
#include "duet/io/error.hpp"

extern char** environ;

namespace duet::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kShippedChecksums[] = {
#include "data_fetch_checksums.inc"
};

// SHA-256 by path relative to the data folder ("cmu/18_01.bvh").
std::map<std::string, std::string> parse_sums(std::istream& in) {
  std::map<std::string, std::string> sums;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string hash, name;
    if (!(fields >> hash >> name)) continue;
    if (name.rfind("./", 0) == 0) name = name.substr(2);
    if (!name.empty() && name[0] == '*') name = name.substr(1);  // sha256sum's binary mark
    sums[name] = hash;
  }
  return sums;
}

const std::map<std::string, std::string>& known_checksums() {
  static const std::map<std::string, std::string> table = [] {
    std::string joined;
    for (const char* line : kShippedChecksums) (joined += line) += '\n';
    std::istringstream in(joined);
    return parse_sums(in);
  }();
  return table;
}

std::map<std::string, std::string> read_sums(const fs::path& path) {
  std::ifstream in(path);
  return parse_sums(in);
}

// The two-person subjects and their trial counts (INDEX-subjects-18-23.txt).
constexpr std::array<std::pair<int, int>, 6> kCmuSubjects = {
    {{18, 15}, {19, 15}, {20, 13}, {21, 13}, {22, 25}, {23, 25}}};

constexpr const char* kCmuBvhBase =
    "https://raw.githubusercontent.com/una-dinosauria/cmu-mocap/"
    "5d98bb6b62b4735d89ff5f53e96899de2b92d8b4/data";
constexpr const char* kBandaiBase =
    "https://raw.githubusercontent.com/BandaiNamcoResearchInc/"
    "Bandai-Namco-Research-Motiondataset/master";

// One file to bring: where it goes under DIR and where its publisher has it.
struct Item {
  std::string relative;  // "cmu/18_01.bvh", "bandai/dataset-1/dataset-1_bow_active_001.bvh"
  std::string upstream;  // the publisher's URL
  std::string trial;     // CMU only: "18_01" (an AMC source may hold it instead)
  bool named = true;     // named on the command line: missing is an error, not a warning
};

std::string set_of(const std::string& relative) { return relative.substr(0, relative.find('/')); }

Item cmu_item(const std::string& trial) {
  const int subject = std::stoi(trial.substr(0, trial.find('_')));
  return {"cmu/" + trial + ".bvh", fmt::format("{}/{:03d}/{}.bvh", kCmuBvhBase, subject, trial),
          trial};
}

// bandai/LICENSE, bandai/README-upstream.md, bandai/dataset-N/{README-upstream.md,cfg/*,<take>}.
std::string bandai_upstream(const std::string& relative) {
  static const std::regex in_dataset("bandai/dataset-([12])/(.*)");
  std::smatch m;
  if (relative == "bandai/README-upstream.md") return fmt::format("{}/README.md", kBandaiBase);
  if (relative == "bandai/LICENSE") {
    return fmt::format("{}/dataset/Bandai-Namco-Research-Motiondataset-1/LICENSE", kBandaiBase);
  }
  if (!std::regex_match(relative, m, in_dataset)) return "";
  const std::string folder =
      fmt::format("{}/dataset/Bandai-Namco-Research-Motiondataset-{}", kBandaiBase, m[1].str());
  const std::string rest = m[2].str();
  if (rest == "README-upstream.md") return folder + "/README.md";
  if (rest.rfind("cfg/", 0) == 0) return folder + "/" + rest;
  return folder + "/data/" + rest;
}

std::vector<Item> bandai_items() {
  std::vector<Item> items;
  for (const auto& [relative, hash] : known_checksums())
    if (set_of(relative) == "bandai") items.push_back({relative, bandai_upstream(relative), ""});
  return items;
}

std::vector<Item> cmu_items() {
  std::vector<Item> items;
  for (const auto& [subject, trials] : kCmuSubjects)
    for (int t = 1; t <= trials; ++t)
      items.push_back(cmu_item(fmt::format("{}_{:02d}", subject, t)));
  return items;
}

struct FetchArgs {
  std::vector<std::string> names;
  std::string source;  // empty: the publishers
  std::string out;
  bool json = false;
};

bool is_url(const std::string& source) {
  return source.rfind("http://", 0) == 0 || source.rfind("https://", 0) == 0;
}

fs::path local_source(const std::string& source) {
  if (source.rfind("file://", 0) == 0) return source.substr(7);
  return source;
}

std::string host_of(const std::string& url) {
  const auto start = url.find("://");
  const std::string rest = start == std::string::npos ? url : url.substr(start + 3);
  return rest.substr(0, rest.find('/'));
}

std::string sha256_bytes(const std::string& bytes) {
  EVP_MD_CTX* context = EVP_MD_CTX_new();
  EVP_DigestInit_ex(context, EVP_sha256(), nullptr);
  EVP_DigestUpdate(context, bytes.data(), bytes.size());
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context, digest, &length);
  EVP_MD_CTX_free(context);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot read", path.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

enum class Download { Ok, NotFound, Unreachable };

// Runs curl without a shell, silent (the caller says what failed). Unreachable: the name does not
// resolve, the connection is refused or times out (curl's exit codes 5, 6, 7, 28); everything else
// that fails is NotFound.
Download download(const std::string& url, const fs::path& target, std::string& reason) {
  std::vector<std::string> argv_strings = {
      "curl", "-fsL", "--retry", "2", "--connect-timeout", "20", "-o", target.string(), url};
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "curl", nullptr, nullptr, argv.data(), environ) != 0) {
    throw IoError("data fetch: cannot run curl (install Debian's curl package)");
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status)) {
    reason = "curl was stopped";
    return Download::Unreachable;
  }
  switch (WEXITSTATUS(status)) {
    case 0:
      return Download::Ok;
    case 5:
      reason = "the proxy's name does not resolve";
      return Download::Unreachable;
    case 6:
      reason = "the name does not resolve";
      return Download::Unreachable;
    case 7:
      reason = "the connection was refused or the host is down";
      return Download::Unreachable;
    case 28:
      reason = "the connection timed out";
      return Download::Unreachable;
    default:
      reason = fmt::format("curl exit status {}", WEXITSTATUS(status));
      return Download::NotFound;
  }
}

// Folders this run made, removed again (deepest first) when they are empty at the end.
class CreatedFolders {
 public:
  void make(const fs::path& folder) {
    std::vector<fs::path> missing;
    for (fs::path p = folder; !p.empty() && !fs::exists(p); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    fs::create_directories(folder);
    made_.insert(made_.end(), missing.begin(), missing.end());
  }
  ~CreatedFolders() {
    std::sort(made_.begin(), made_.end(),
              [](const fs::path& a, const fs::path& b) { return a.string() > b.string(); });
    for (const fs::path& p : made_) {
      std::error_code ignored;  // a folder that is not empty stays
      if (fs::is_directory(p, ignored) && fs::is_empty(p, ignored)) fs::remove(p, ignored);
    }
  }

 private:
  std::vector<fs::path> made_;
};

struct Fetched {
  std::string relative;
  std::string sha256;
  std::string verified_by;  // "duet", "duet (line ends made LF)", "source SHA256SUMS", or ""
};

class Fetcher {
 public:
  Fetcher(const FetchArgs& args, fs::path out) : args_(args), out_(std::move(out)) {
    if (!args.source.empty() && !is_url(args.source)) {
      const fs::path root = local_source(args.source);
      // DIR/SHA256SUMS names files from DIR ("./cmu/18_01.bvh"); a flat CMU folder's by name.
      for (const auto& [name, hash] : read_sums(root / "SHA256SUMS")) {
        source_sums_[name] = hash;
        if (name.find('/') == std::string::npos) source_sums_["cmu/" + name] = hash;
      }
      for (const auto& [name, hash] : read_sums(root / "cmu" / "SHA256SUMS"))
        source_sums_["cmu/" + name] = hash;
      for (const auto& [name, hash] : read_sums(root / "bandai" / "SHA256SUMS"))
        source_sums_["bandai/" + name] = hash;
    }
  }

  // Brings one item. One of a set that the source lacks is a warning (a local copy may hold
  // part of a set); a named one is an IoError.
  void fetch(const Item& item) {
    try {
      fetch_one(item);
    } catch (const NotThere& e) {
      if (item.named) throw IoError(e.what());
      warn(fmt::format("{}; skipped", e.what()));
      missing_.push_back(item.relative);
    }
  }

  const std::vector<std::string>& missing() const { return missing_; }

  // Records what was fetched in DIR/<set>/SHA256SUMS, keeping the entries already there.
  void write_sums() const {
    std::map<std::string, std::vector<const Fetched*>> by_set;
    for (const auto& f : fetched_) by_set[set_of(f.relative)].push_back(&f);
    for (const auto& [set, files] : by_set) {
      const fs::path path = out_ / set / "SHA256SUMS";
      auto sums = read_sums(path);
      for (const Fetched* f : files) sums[f->relative.substr(set.size() + 1)] = f->sha256;
      write_file_atomically(path, [&](std::ostream& stream) {
        for (const auto& [name, hash] : sums) stream << hash << "  " << name << "\n";
      });
    }
  }

  const std::vector<Fetched>& fetched() const { return fetched_; }

 private:
  struct NotThere : std::runtime_error {
    using std::runtime_error::runtime_error;
  };

  // A CMU trial may come as AMC + ASF; throws NotThere when it is nowhere.
  void fetch_one(const Item& item) {
    if (try_file(item.relative, candidates(item.relative, item.upstream))) return;
    if (!item.trial.empty()) {
      const std::string subject = item.trial.substr(0, item.trial.find('_'));
      const std::string amc = "cmu/" + item.trial + ".amc", asf = "cmu/" + subject + ".asf";
      if (try_file(amc, amc_candidates(item.trial + ".amc", subject))) {
        if (!fs::exists(out_ / asf) && !try_file(asf, amc_candidates(subject + ".asf", subject))) {
          throw NotThere(fmt::format("data fetch: skeleton {}.asf for trial {} not found at {}",
                                     subject, item.trial, source_name()));
        }
        return;
      }
      throw NotThere(fmt::format(
          "data fetch: trial {} not found at {} (looked for {}.bvh{})", item.trial, source_name(),
          item.trial, args_.source.empty() ? "" : fmt::format(" and {}.amc", item.trial)));
    }
    throw NotThere(fmt::format("data fetch: {} not found at {}", item.relative, source_name()));
  }

  std::string source_name() const {
    return args_.source.empty() ? "the publishers' sites" : args_.source;
  }

  // Where `relative` may be: the publisher's URL, or the source laid out like DIR (a flat CMU
  // folder also holds <trial>.bvh).
  std::vector<std::string> candidates(const std::string& relative,
                                      const std::string& upstream) const {
    if (args_.source.empty()) return {upstream};
    if (is_url(args_.source)) return {args_.source + "/" + relative};
    const fs::path root = local_source(args_.source);
    std::vector<std::string> paths = {(root / relative).string()};
    if (set_of(relative) == "cmu") {
      const std::string name = fs::path(relative).filename().string();
      paths.push_back((root / name).string());
      paths.push_back((root / name.substr(0, name.find('_')) / name).string());
    }
    return paths;
  }

  std::vector<std::string> amc_candidates(const std::string& name,
                                          const std::string& subject) const {
    if (args_.source.empty()) return {};  // the BVH conversion is the publisher's form
    if (is_url(args_.source)) return {args_.source + "/" + subject + "/" + name};
    const fs::path root = local_source(args_.source);
    return {(root / "cmu" / name).string(), (root / name).string(),
            (root / subject / name).string()};
  }

  bool try_file(const std::string& relative, const std::vector<std::string>& where) {
    const fs::path target = out_ / relative;
    for (const std::string& from : where) {
      const bool remote = is_url(from);
      if (!remote && !fs::is_regular_file(from)) continue;
      folders_.make(target.parent_path());
      AtomicOutputPath out(target);
      if (remote) {
        std::string reason;
        const Download result = download(from, out.temporary(), reason);
        if (result == Download::Unreachable) {
          throw IoError(fmt::format("data fetch: cannot reach {} ({}; is this machine offline?)",
                                    host_of(from), reason));
        }
        if (result == Download::NotFound) continue;
      } else {
        fs::copy_file(from, out.temporary(), fs::copy_options::overwrite_existing);
      }
      install(relative, out);
      return true;
    }
    return false;
  }

  // Checks the file in `out` and renames it into place; throws on a checksum mismatch.
  void install(const std::string& relative, AtomicOutputPath& out) {
    std::string bytes = read_bytes(out.temporary());
    Fetched f{relative, sha256_bytes(bytes), ""};
    if (auto it = known_checksums().find(relative); it != known_checksums().end()) {
      if (f.sha256 != it->second) {
        std::string lf = bytes;
        lf.erase(std::remove(lf.begin(), lf.end(), '\r'), lf.end());
        if (lf.size() == bytes.size() || sha256_bytes(lf) != it->second) {
          throw IoError(fmt::format("data fetch: {} has SHA-256 {}, expected {}; not installed",
                                    relative, f.sha256, it->second));
        }
        write_file_atomically(
            out.temporary(), [&](std::ostream& s) { s << lf; }, true);
        f.sha256 = it->second;
        f.verified_by = "duet (line ends made LF)";
      } else {
        f.verified_by = "duet";
      }
    } else if (auto jt = source_sums_.find(relative); jt != source_sums_.end()) {
      if (jt->second != f.sha256) {
        throw IoError(fmt::format("data fetch: {} has SHA-256 {}, the source's SHA256SUMS says {}",
                                  relative, f.sha256, jt->second));
      }
      f.verified_by = "source SHA256SUMS";
    }
    out.commit();
    fetched_.push_back(f);
  }

  const FetchArgs& args_;
  fs::path out_;
  std::map<std::string, std::string> source_sums_;
  CreatedFolders folders_;
  std::vector<Fetched> fetched_;
  std::vector<std::string> missing_;
};

std::vector<Item> items_for(const FetchArgs& args, std::vector<std::string>& problems) {
  static const std::regex trial_pattern("([0-9]{1,3})_([0-9]{1,3})");
  std::vector<Item> items;
  for (const auto& name : args.names) {
    const auto add_set = [&](std::vector<Item> more) {
      for (auto& item : more) item.named = false;
      items.insert(items.end(), more.begin(), more.end());
    };
    if (name == "cmu" || name == "all") add_set(cmu_items());
    if (name == "bandai" || name == "all") add_set(bandai_items());
    if (name == "cmu" || name == "bandai" || name == "all") continue;
    if (std::regex_match(name, trial_pattern)) {
      items.push_back(cmu_item(name));
    } else {
      problems.push_back(fmt::format(
          "'{}' is neither a CMU trial name like 18_01 nor one of cmu, bandai, all", name));
    }
  }
  std::set<std::string> seen;
  std::vector<Item> unique;
  for (auto& item : items)
    if (seen.insert(item.relative).second) unique.push_back(std::move(item));
  return unique;
}

void run(FetchArgs args) {
  while (args.source.size() > 1 && args.source.back() == '/') args.source.pop_back();
  std::vector<std::string> problems;
  const std::vector<Item> items = items_for(args, problems);
  if (!args.source.empty() && !is_url(args.source) &&
      !fs::is_directory(local_source(args.source))) {
    problems.push_back(
        fmt::format("source '{}' is neither an http(s) URL nor a folder", args.source));
  }
  if (!problems.empty())
    throw InvalidArgument(fmt::format("data fetch: {}", fmt::join(problems, "; ")));

  fs::path out = args.out;
  if (out.empty()) {
    const char* env = std::getenv("DUET_DATA");
    out = (env != nullptr && *env != '\0') ? fs::path(env) : fs::path("duet-data");
  }

  Fetcher fetcher(args, out);
  try {
    // A bar for the sets (hundreds of files), none for a few trials or --json.
    std::optional<ProgressBar> bar;
    if (items.size() > 20 && !args.json) bar.emplace("fetching", static_cast<long>(items.size()));
    for (std::size_t i = 0; i < items.size(); ++i) {
      fetcher.fetch(items[i]);
      if (bar) bar->update(static_cast<long>(i + 1));
    }
    if (bar) bar->finish();
  } catch (...) {
    fetcher.write_sums();  // what did arrive, verified, stays recorded
    throw;
  }
  fetcher.write_sums();

  nlohmann::json report = nlohmann::json::array();
  for (const auto& f : fetcher.fetched()) {
    report.push_back(
        {{"file", (out / f.relative).string()},
         {"sha256", f.sha256},
         {"verified_by", f.verified_by.empty() ? nullptr : nlohmann::json(f.verified_by)}});
    if (!args.json) {
      fmt::print("{}  {}\n", (out / f.relative).string(),
                 f.verified_by.empty() ? "no published checksum (recorded in SHA256SUMS)"
                                       : "checksum verified (" + f.verified_by + ")");
    }
  }
  if (!fetcher.missing().empty() && !args.json) {
    fmt::print("{} of {} files were not at the source (warned above)\n", fetcher.missing().size(),
               items.size());
  }
  if (args.json)
    print_json({{"out", out.string()}, {"files", report}, {"missing", fetcher.missing()}});
}

void setup(CLI::App& root) {
  const auto data = root.get_subcommands([](CLI::App* app) { return app->get_name() == "data"; });
  CLI::App* parent =
      data.empty() ? root.add_subcommand("data", "Get and lay out data sets") : data.front();
  parent->require_subcommand(1);
  auto args = std::make_shared<FetchArgs>();
  auto* command = parent->add_subcommand(
      "fetch",
      "Fetch the public motion data (CMU two-person trials, Bandai Namco takes) into DIR/cmu and "
      "DIR/bandai, verifying checksums");
  command
      ->add_option("names", args->names,
                   "CMU trials (e.g. 18_01 19_01), or cmu (every trial of subjects 18-23), "
                   "bandai (the Bandai Namco takes) or all")
      ->required();
  command->add_option("--from", args->source,
                      "a folder or file:// URL laid out like DIR (or holding CMU files flat), or "
                      "an http(s) URL laid out like DIR or like mocap.cs.cmu.edu/subjects "
                      "(default: where the data is published)");
  command->add_option("--out", args->out,
                      "where to lay the data out (default: $DUET_DATA, else ./duet-data)");
  command->add_flag("--json", args->json, "print what was fetched as JSON");
  command->callback([args] { run(*args); });
}

}  // namespace

DUET_REGISTER_COMMAND(90, data_fetch, setup);

}  // namespace duet::cli
