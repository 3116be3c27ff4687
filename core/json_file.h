// Reading a JSON file with errors that name it (the project's JSON inputs: scene files, detections, kept states,
// calibration pairs).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace affctx {

// The parsed file. A file that cannot be read is std::runtime_error "<file>: cannot read <what>"; text that is not
// JSON (NaN and Infinity are not) is std::runtime_error "<file>: not JSON: <parser's message>".
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what = "the file");

}  // namespace affctx
