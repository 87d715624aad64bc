#include "test_support.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

namespace duet::test {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("DUET_DATA"); env != nullptr && *env != '\0') return env;
  return DUET_TEST_DATA_DEFAULT;
}
std::filesystem::path fixtures_dir() { return DUET_FIXTURES_DIR; }
std::filesystem::path reference_dir() { return DUET_REFERENCE_DIR; }
std::filesystem::path duet_binary() { return DUET_BINARY; }

bool browser_available() {
  return std::filesystem::exists(DUET_WEB_NODE_MODULES "/playwright-core") &&
         std::filesystem::exists(DUET_CHROMIUM) && run_command("node --version") == 0;
}

int run_browser_check(const std::string& script, const std::string& args, std::string* output) {
  const std::string command = std::string("NODE_PATH='") + DUET_WEB_NODE_MODULES +
                              "' DUET_CHROMIUM='" + DUET_CHROMIUM + "' node '" +
                              DUET_BROWSER_TESTS_DIR + "/" + script + "' " + args;
  return run_command(command, output);
}

TempDir::TempDir() {
  std::random_device device;
  std::mt19937_64 rng(device());
  path_ = std::filesystem::temp_directory_path() /
          ("duet-test-" + std::to_string(rng() % 1000000000ULL));
  std::filesystem::create_directories(path_);
}
TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

int run_command(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer{};
  std::string text;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) text += buffer.data();
  int status = ::pclose(pipe);
  if (output != nullptr) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string quoted(const std::filesystem::path& path) {
  const std::string& text = path.native();
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out += text;
  out += '\'';
  return out;
}

std::string duet() { return quoted(duet_binary()); }

std::string duet_command(std::string_view arguments) {
  std::string command = duet();
  command.reserve(command.size() + 1 + arguments.size());
  command += ' ';
  command += arguments;
  return command;
}

std::string duet_command(std::initializer_list<std::string> parts) {
  std::string command = duet();
  for (const auto& part : parts) {
    command += ' ';
    command += part;
  }
  return command;
}

std::string stdout_only(std::string_view command) {
  static constexpr std::string_view kTail = " 2>/dev/null)";
  std::string out;
  out.reserve(1 + command.size() + kTail.size());
  out += '(';
  out += command;
  out += kTail;
  return out;
}

int run_text(const std::string& arguments, std::string* output) {
  return run_command(duet_command(arguments), output);
}

int run_stdout(const std::string& arguments, std::string* output) {
  return run_command(stdout_only(duet_command(arguments)), output);
}

int run_split(const std::string& arguments, std::string* out, std::string* errors) {
  const TempDir dir;
  const std::filesystem::path err_file = dir / "stderr.txt";
  // In a subshell: run_command appends 2>&1, which would otherwise win over this redirection.
  std::string command(1, '(');
  command += duet_command(arguments);
  command += " 2>";
  command += quoted(err_file);
  command += ')';
  const int status = run_command(command, out);
  if (errors != nullptr) *errors = read_text(err_file);
  return status;
}

int run_json(const std::string& arguments, nlohmann::json& out) {
  std::string text;
  const int status = run_stdout(arguments, &text);
  if (status == 0) out = nlohmann::json::parse(text);
  return status;
}

}  // namespace duet::test
