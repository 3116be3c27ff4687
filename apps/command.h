// Subcommand registry of the `affctx` executable. Each apps/cmd_*.cpp registers its subcommands with a static
// Registration; main() builds the CLI11 tree from the registry, so adding a command touches no other file.
// A name with a space ("bench ops") is a subcommand of a group registered with register_group ("bench").
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace affctx::apps {

struct Command {
  std::string name;     // "train", or "bench ops" under the group "bench"
  std::string summary;  // one line for `affctx --help`
  // Adds the options to `sub` and sets its callback; the callback throws std::exception on failure.
  std::function<void(CLI::App& sub)> setup;
};

std::vector<Command>& command_registry();
std::vector<std::pair<std::string, std::string>>& group_registry();

struct Registration {
  Registration(std::string name, std::string summary, std::function<void(CLI::App&)> setup) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(setup)});
  }
};
struct GroupRegistration {
  GroupRegistration(std::string name, std::string summary) {
    group_registry().emplace_back(std::move(name), std::move(summary));
  }
};

}  // namespace affctx::apps
