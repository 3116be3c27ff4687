#include "core/json_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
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
  if (!value.is_number()) {
    // A list or an object is named by its type: printing it whole could be the whole file.
    throw std::invalid_argument(where + ": expected a number, got " +
                                (value.is_structured() ? std::string(value.type_name()) : value.dump()));
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument(where + ": not a finite number");
  return v;
}

bool json_format_is(const nlohmann::json& j, const std::string& format) {
  return j.is_object() && j.contains("format") && j["format"].is_string() && j["format"].get<std::string>() == format;
}

double json_number_in(const nlohmann::json& value, const std::string& where, double lo, double hi) {
  const double v = finite_json_number(value, where);
  if (v < lo || v > hi) {
    std::ostringstream range;
    range << where << ": " << v << " is outside [" << lo << ", " << hi << "]";
    throw std::invalid_argument(range.str());
  }
  return v;
}

}  // namespace affctx
