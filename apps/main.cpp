// affctx: one executable, git-style subcommands. See apps/command.h for how commands register.
#include <algorithm>
#include <iostream>
#include <map>

#include "apps/command.h"
#include "train/memory.h"

namespace affctx::apps {

std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}
std::vector<std::pair<std::string, std::string>>& group_registry() {
  static std::vector<std::pair<std::string, std::string>> registry;
  return registry;
}

}  // namespace affctx::apps

int main(int argc, char** argv) {
  using namespace affctx::apps;
  affctx::train::tune_allocator_for_training();
  CLI::App app{"affctx: train, evaluate and act on AffContext, the category-agnostic affordance detector"};
  app.set_version_flag("--version", std::string("affctx ") + AFFCTX_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::map<std::string, CLI::App*> groups;
  auto groups_sorted = group_registry();
  std::sort(groups_sorted.begin(), groups_sorted.end());
  for (const auto& [name, summary] : groups_sorted) {
    groups[name] = app.add_subcommand(name, summary);
    groups[name]->require_subcommand(1);
  }
  for (const auto& cmd : commands) {
    CLI::App* parent = &app;
    std::string leaf = cmd.name;
    const auto space = cmd.name.find(' ');
    if (space != std::string::npos) {
      const std::string group = cmd.name.substr(0, space);
      if (!groups.count(group)) {
        groups[group] = app.add_subcommand(group, group + " commands");
        groups[group]->require_subcommand(1);
      }
      parent = groups[group];
      leaf = cmd.name.substr(space + 1);
    }
    CLI::App* sub = parent->add_subcommand(leaf, cmd.summary);
    cmd.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "affctx: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
