#include "core/json_file.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace affctx {

nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read " + what);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
}

double finite_json_number(const nlohmann::json& value, const std::string& where) {
  if (!value.is_number()) throw std::invalid_argument(where + ": expected a number, got " + value.dump());
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument(where + ": not a finite number");
  return v;
}

}  // namespace affctx
