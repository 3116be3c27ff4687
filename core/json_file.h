// Reading a JSON file and its values with errors that name them (the project's JSON inputs: scene files, detections, kept states,
// calibration pairs).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace affctx {

// The parsed file. A file that cannot be read is std::runtime_error "<file>: cannot read <what>"; text that is not
// JSON (NaN and Infinity are not) is std::runtime_error "<file>: not JSON: <parser's message>".
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what = "the file");

// A finite number; otherwise std::invalid_argument "<where>: expected a number, got <value>" or "<where>: not a
// finite number".
double finite_json_number(const nlohmann::json& value, const std::string& where);
// Whether `j` is an object whose "format" is `format` (a "format" of another type is simply not it).
bool json_format_is(const nlohmann::json& j, const std::string& format);
// A finite number in [lo, hi] (what a float or an int field can hold, say); otherwise std::invalid_argument
// "<where>: ..." as finite_json_number, or "<where>: <value> is outside [lo, hi]".
double json_number_in(const nlohmann::json& value, const std::string& where, double lo, double hi);

}  // namespace affctx
