#include "trials/trial_page.h"

#include <fstream>
#include <map>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "eval/html_page.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;

std::string field(const nlohmann::json& record, const char* key) {
  return record.contains(key) && record[key].is_string() ? record[key].get<std::string>() : std::string();
}

// One picture per (method, stage, failure kind): the first such trial in the file that has one.
std::string failure_pictures(const fs::path& trials_dir) {
  const fs::path jsonl = trials_dir / "trials.jsonl";
  std::ifstream in(jsonl);
  if (!in) throw std::runtime_error("report: cannot read " + jsonl.string());
  std::map<std::tuple<std::string, std::string, std::string>, nlohmann::json> first;
  std::vector<std::tuple<std::string, std::string, std::string>> order;
  size_t line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    nlohmann::json record;
    try {
      record = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(jsonl.string() + ":" + std::to_string(line_number) + ": not a JSON record (" +
                               e.what() + ")");
    }
    const std::string failure = field(record, "failure"), picture = field(record, "picture");
    if (failure.empty() || picture.empty() || !fs::exists(trials_dir / picture)) continue;
    const auto key = std::make_tuple(field(record, "method"), field(record, "failed_stage"), failure);
    if (first.emplace(key, record).second) order.push_back(key);
  }
  if (order.empty()) return "<p class=\"note\">No failed trial with a picture.</p>\n";
  std::string html = "<p class=\"note\">One trial of each kind of failure, as the arm's camera saw it (click to "
                     "enlarge); every trial's picture is under " +
                     eval::html_escape((trials_dir / "pictures").string()) + ".</p>\n<div class=\"gallery-row\">\n";
  for (const auto& key : order) {
    const nlohmann::json& record = first.at(key);
    const std::string caption = std::get<0>(key) + " - " + std::get<1>(key) + " - " + std::get<2>(key) + " (" +
                                field(record, "scenario") + ", " + field(record, "row") + "): " +
                                field(record, "message");
    const std::string picture = read_file_bytes(trials_dir / field(record, "picture"), "a trial's picture");
    html += "<figure class=\"shot\">" + eval::inline_image(picture, "image/jpeg", caption) +
            "<figcaption>" + eval::html_escape(caption) + "</figcaption></figure>\n";
  }
  return html + "</div>\n";
}

}  // namespace

eval::ReportSection trials_report_section(const fs::path& trials_dir) {
  const fs::path tables = trials_dir / "tables.md";
  if (!fs::exists(tables))
    throw std::runtime_error("report: " + trials_dir.string() + " is not a trials folder (no tables.md; `affctx "
                             "trials --out DIR` writes one)");
  std::string html = eval::markdown_to_html(read_file_bytes(tables, "the trial tables"));
  if (fs::exists(trials_dir / "failures.md"))
    html += "<h3>Failures by stage and kind</h3>\n" +
            eval::markdown_to_html(read_file_bytes(trials_dir / "failures.md", "the failures table"));
  html += "<h3>What the failures looked like</h3>\n" + failure_pictures(trials_dir);
  return {"trials", "Manipulation trials", html};
}

}  // namespace affctx::arm
