#include "core/csv_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace affctx {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::vector<CsvRow> read_csv_rows(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + what + " " + file.string());
  std::vector<CsvRow> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    rows.push_back({file.string() + ":" + std::to_string(line_no), split_csv_line(line)});
  }
  return rows;
}

}  // namespace affctx
