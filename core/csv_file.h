// Comma-separated files as the project writes and ships them: no quoting, '#' lines are comments.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace affctx {

// "a,b,,c" -> {"a", "b", "", "c"}; a trailing comma ends with an empty field.
std::vector<std::string> split_csv_line(const std::string& line);

struct CsvRow {
  std::string where;                // "<file>:<line>", for messages
  std::vector<std::string> fields;
};

// Every row of the file but empty lines and '#' comments (a CR before the newline is dropped). Throws
// std::runtime_error "cannot open <what> <file>" when the file cannot be read.
std::vector<CsvRow> read_csv_rows(const std::filesystem::path& file, const std::string& what);

}  // namespace affctx
