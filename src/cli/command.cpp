#include "command.hpp"

#include <algorithm>
#include <vector>

namespace duet::cli {
namespace {

struct Entry {
  int order;
  std::string name;
  CommandSetup setup;
};

std::vector<Entry>& registry() {
  static std::vector<Entry> entries;
  return entries;
}

}  // namespace

bool register_command(int order, const std::string& name, CommandSetup setup) {
  registry().push_back({order, name, std::move(setup)});
  return true;
}

void install_commands(CLI::App& root) {
  auto entries = registry();
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.order != b.order ? a.order < b.order : a.name < b.name;
  });
  for (const auto& entry : entries) entry.setup(root);
}

}  // namespace duet::cli
