#include "train/loss_log.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/csv_file.h"

namespace affctx {
namespace train {
namespace {

std::string header_for(const std::vector<std::string>& terms) {
  std::string header = "iteration";
  for (const std::string& term : terms) header += "," + term;
  return header + ",lr,seconds";
}

double parse_number(const std::string& text, const std::filesystem::path& path, size_t line_number) {
  try {
    size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
    // "nan" and "inf" parse; anything else falls through to the error below.
  }
  throw std::runtime_error(path.string() + ":" + std::to_string(line_number) + ": not a number: \"" + text + "\"");
}

}  // namespace

LossTable read_loss_log(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the loss log");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ": empty loss log (no header)");
  const std::vector<std::string> header = split_csv_line(line);
  if (header.size() < 3 || header.front() != "iteration" || header[header.size() - 2] != "lr" ||
      header.back() != "seconds")
    throw std::runtime_error(path.string() + ":1: expected the header iteration,<terms...>,lr,seconds");
  LossTable table;
  table.terms.assign(header.begin() + 1, header.end() - 2);
  table.values.resize(table.terms.size());
  size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const std::vector<std::string> fields = split_csv_line(line);
    // A run killed mid-write can leave a short last row; it is the only malformed row a log may have.
    if (fields.size() != header.size()) {
      if (in.peek() == std::ifstream::traits_type::eof()) break;
      throw std::runtime_error(path.string() + ":" + std::to_string(line_number) + ": expected " +
                               std::to_string(header.size()) + " fields, got " + std::to_string(fields.size()));
    }
    const double iteration = parse_number(fields[0], path, line_number);
    if (!(iteration >= 0 && iteration <= 9.0e15) || iteration != std::floor(iteration))
      throw std::runtime_error(path.string() + ":" + std::to_string(line_number) + ": the iteration \"" + fields[0] +
                               "\" is not a whole number of at most 15 digits");
    table.iterations.push_back(static_cast<int64_t>(iteration));
    for (size_t t = 0; t < table.terms.size(); ++t)
      table.values[t].push_back(parse_number(fields[t + 1], path, line_number));
    table.lr.push_back(parse_number(fields[fields.size() - 2], path, line_number));
    table.seconds.push_back(parse_number(fields.back(), path, line_number));
  }
  return table;
}

LossLog::LossLog(std::filesystem::path path, std::vector<std::string> terms, std::optional<int64_t> resume_after)
    : path_(std::move(path)), terms_(std::move(terms)) {
  for (const std::string& term : terms_)
    if (term.empty() || term.find_first_of(",\n") != std::string::npos || term == "lr" || term == "seconds" ||
        term == "iteration")
      throw std::invalid_argument("loss log: bad term name \"" + term + "\"");
  std::string kept = header_for(terms_) + "\n";
  if (resume_after && std::filesystem::exists(path_)) {
    std::ifstream in(path_);
    std::string line;
    std::getline(in, line);
    if (line != header_for(terms_))
      throw std::runtime_error(path_.string() + ": cannot resume: its columns \"" + line + "\" differ from \"" +
                               header_for(terms_) + "\"");
    while (std::getline(in, line)) {
      const std::vector<std::string> fields = split_csv_line(line);
      if (fields.size() != terms_.size() + 3) continue;  // a row cut short by the crash
      try {
        if (std::stoll(fields[0]) <= *resume_after) kept += line + "\n";
      } catch (const std::exception&) {
        // unreadable row: dropped
      }
    }
  }
  std::filesystem::create_directories(path_.has_parent_path() ? path_.parent_path() : ".");
  write_file_atomically(path_, kept);
  out_.open(path_, std::ios::app);
  if (!out_) throw std::runtime_error(path_.string() + ": cannot open the loss log for appending");
}

void LossLog::append(int64_t iteration, const std::vector<double>& values, double lr, double seconds) {
  if (values.size() != terms_.size())
    throw std::invalid_argument("loss log: " + std::to_string(values.size()) + " values for " +
                                std::to_string(terms_.size()) + " terms");
  std::ostringstream row;
  row << iteration << std::setprecision(9);
  for (double value : values) row << ',' << value;
  row << ',' << lr << ',' << seconds << '\n';
  out_ << row.str();
  out_.flush();
  if (!out_) throw std::runtime_error(path_.string() + ": cannot append to the loss log (disk full?)");
}

}  // namespace train
}  // namespace affctx
