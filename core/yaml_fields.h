// Reading hand-written YAML sections field by field, for the sections whose shape goes beyond core/config.h's dotted
// getters (lists of maps: the arm's joints; a camera pose given three ways; the act options). One set of readers
// for every such section, so each names a bad value the same way: std::invalid_argument
//   "<where>: <key>: <message> (line N)"
// with the file (or another source) as `where`, the dotted key as a user finds it in the file, and the line when
// yaml-cpp knows it.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace affctx::yaml_fields {

[[noreturn]] void fail(const std::string& where, const std::string& key, const YAML::Node& node,
                       const std::string& message);

// The file as one YAML document. Throws std::runtime_error "<file>: cannot read <what>" or
// "<file>:<line>: malformed YAML: ...".
YAML::Node load_file(const std::filesystem::path& file, const std::string& what);

void require_map(const YAML::Node& node, const std::string& where, const std::string& key);
// A map whose keys are all in `known`; the first other key fails, listing the known ones.
void reject_unknown_keys(const YAML::Node& map, const std::set<std::string>& known, const std::string& where,
                         const std::string& key);

// A finite number.
double number(const YAML::Node& node, const std::string& where, const std::string& key);
// A finite number in [lo, hi].
double number_in(const YAML::Node& node, const std::string& where, const std::string& key, double lo, double hi);
// A list of finite numbers, of `expected_size` entries unless it is -1.
std::vector<double> numbers(const YAML::Node& node, const std::string& where, const std::string& key,
                            int expected_size = -1);
// [x, y, z].
Eigen::Vector3d vector3(const YAML::Node& node, const std::string& where, const std::string& key);

}  // namespace affctx::yaml_fields
