#include "core/yaml_fields.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace affctx::yaml_fields {

void fail(const std::string& where, const std::string& key, const YAML::Node& node, const std::string& message) {
  std::string text = where + ": " + key + ": " + message;
  if (node.IsDefined() && node.Mark().line >= 0) text += " (line " + std::to_string(node.Mark().line + 1) + ")";
  throw std::invalid_argument(text);
}

YAML::Node load_file(const std::filesystem::path& file, const std::string& what) {
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(file.string() + ": cannot read " + what);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

void require_map(const YAML::Node& node, const std::string& where, const std::string& key) {
  if (!node.IsMap()) fail(where, key, node, "expected a map");
}

void reject_unknown_keys(const YAML::Node& map, const std::set<std::string>& known, const std::string& where,
                         const std::string& key) {
  for (const auto& entry : map) {
    const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (!known.count(name)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(where, key.empty() ? name : key + "." + name, entry.first, "unknown key (known: " + list + ")");
    }
  }
}

double number(const YAML::Node& node, const std::string& where, const std::string& key) {
  if (!node.IsScalar()) fail(where, key, node, "expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value))
    fail(where, key, node, "expected a number, got \"" + node.Scalar() + "\"");
  if (!std::isfinite(value)) fail(where, key, node, "expected a finite number, got " + node.Scalar());
  return value;
}

double number_in(const YAML::Node& node, const std::string& where, const std::string& key, double lo, double hi) {
  const double value = number(node, where, key);
  if (value < lo || value > hi) {
    std::ostringstream m;
    m << value << " is outside [" << lo << ", " << hi << "]";
    fail(where, key, node, m.str());
  }
  return value;
}

std::vector<double> numbers(const YAML::Node& node, const std::string& where, const std::string& key,
                            int expected_size) {
  if (!node.IsSequence()) fail(where, key, node, "expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size)
    fail(where, key, node, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(node.size()));
  std::vector<double> values;
  for (size_t i = 0; i < node.size(); ++i) values.push_back(number(node[i], where, key + "[" + std::to_string(i) + "]"));
  return values;
}

Eigen::Vector3d vector3(const YAML::Node& node, const std::string& where, const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) fail(where, key, node, "expected a list of 3 numbers [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = number(node[i], where, key + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace affctx::yaml_fields
