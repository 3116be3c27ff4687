#include "trials/trial_report.h"

#include "core/csv_file.h"
#include "core/table_text.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>

namespace affctx::arm {
namespace {

int count_field(const std::string& text, const std::string& where) {
  size_t used = 0;
  int value = -1;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || value < 0 || value > 10)
    throw std::runtime_error(where + ": count '" + text + "' is not a whole number in 0..10");
  return value;
}

const char* scenario_title(const std::string& scenario) {
  if (scenario == "seen") return "Seen categories (similar / dissimilar instance)";
  if (scenario == "multiple") return "Multiple objects (one with the target affordance)";
  if (scenario == "unseen") return "Unseen objects";
  if (scenario == "task") return "Task-oriented grasping (grasp + tool use)";
  return "Compound tasks (PDDL, class-aware detector, state keeper)";
}

}  // namespace

std::vector<PaperTrialRow> read_paper_manipulation(const std::filesystem::path& file) {
  std::vector<PaperTrialRow> rows;
  for (const CsvRow& csv : read_csv_rows(file, "the published manipulation results")) {
    const std::vector<std::string>& f = csv.fields;
    if (f.size() == 8 && f[0] == "table" && f[1] == "object") continue;  // a header line
    if (f.size() != 8) throw std::runtime_error(csv.where + ": expected 8 columns, found " + std::to_string(f.size()));
    PaperTrialRow row{f[0], f[1], f[2], f[3], f[4], count_field(f[5], csv.where), count_field(f[6], csv.where),
                      count_field(f[7], csv.where)};
    if (!(row.perception >= row.plan && row.plan >= row.act))
      throw std::runtime_error(csv.where + ": the stages must not grow (perception >= plan >= act)");
    rows.push_back(std::move(row));
  }
  return rows;
}

StageCounts count_stages(const std::vector<TrialResult>& results, const std::string& case_id, const std::string& method) {
  StageCounts n;
  for (const auto& r : results)
    if (r.method == method && r.c.id() == case_id) {
      ++n.trials;
      n.perception += r.perception;
      n.plan += r.plan;
      n.act += r.act;
    }
  return n;
}

std::string trial_tables(const std::vector<TrialResult>& results, const std::vector<std::string>& methods,
                         const std::vector<PaperTrialRow>& paper, TableFormat format) {
  std::ostringstream out;
  const bool md = format == TableFormat::kMarkdown;
  std::vector<std::string> paper_methods;
  for (const auto& p : paper)
    if (std::find(paper_methods.begin(), paper_methods.end(), p.method) == paper_methods.end())
      paper_methods.push_back(p.method);
  for (const std::string& scenario : scenario_names()) {
    std::vector<TrialCase> cases;
    for (const TrialCase& c : trial_cases(scenario))
      if (std::any_of(results.begin(), results.end(), [&](const TrialResult& r) { return r.c.id() == c.id(); }))
        cases.push_back(c);
    if (cases.empty()) continue;
    const bool seen = scenario == "seen";
    std::vector<std::string> columns;
    for (const auto& m : paper_methods) columns.push_back(m + " (paper)");
    for (const auto& m : methods) columns.push_back(m);
    if (md) {
      out << "### " << scenario_title(scenario) << "\n\n| object |" << (seen ? " instance |" : "") << " affordance |";
      for (const auto& c : columns) out << " " << c << " Perc | Plan | Act |";
      out << "\n|---|" << (seen ? "---|" : "") << "---|";
      for (size_t k = 0; k < columns.size(); ++k) out << "---:|---:|---:|";
      out << "\n";
    } else {
      out << "% " << scenario_title(scenario) << "\n\\begin{tabular}{l" << (seen ? "l" : "") << "l";
      for (size_t k = 0; k < columns.size(); ++k) out << "|rrr";
      out << "}\n\\hline\nobject" << (seen ? " & instance" : "") << " & affordance";
      for (const auto& c : columns) out << " & \\multicolumn{3}{c}{" << latex_escape(c) << "}";
      out << " \\\\\n &" << (seen ? " &" : "");
      for (size_t k = 0; k < columns.size(); ++k) out << " & Perc & Plan & Act";
      out << " \\\\\n\\hline\n";
    }
    for (const TrialCase& c : cases) {
      std::vector<std::string> cells;
      for (const auto& m : paper_methods) {
        const auto it = std::find_if(paper.begin(), paper.end(), [&](const PaperTrialRow& p) {
          return p.method == m && p.table == scenario && p.object == c.row && p.similar == c.similar;
        });
        for (int stage = 0; stage < 3; ++stage)
          cells.push_back(it == paper.end() ? "-"
                                            : std::to_string(stage == 0 ? it->perception : stage == 1 ? it->plan : it->act));
      }
      for (const auto& m : methods) {
        const StageCounts n = count_stages(results, c.id(), m);
        const std::string of = n.trials == 10 ? "" : "/" + std::to_string(n.trials);
        if (n.trials == 0) cells.insert(cells.end(), {"-", "-", "-"});
        else cells.insert(cells.end(), {std::to_string(n.perception) + of, std::to_string(n.plan) + of,
                                        std::to_string(n.act) + of});
      }
      const std::string instance = c.similar == "yes" ? "similar" : "dissimilar";
      if (md) {
        out << "| " << c.row << " |" << (seen ? " " + instance + " |" : "") << " " << c.affordance << " |";
        for (const auto& cell : cells) out << " " << cell << " |";
      } else {
        out << latex_escape(c.row) << (seen ? " & " + instance : "") << " & " << latex_escape(c.affordance);
        for (const auto& cell : cells) out << " & " << cell;
        out << " \\\\";
      }
      out << "\n";
    }
    out << (md ? "\n" : "\\hline\n\\end{tabular}\n\n");
  }
  return out.str();
}

std::string failure_table(const std::vector<TrialResult>& results, const std::vector<std::string>& methods) {
  std::ostringstream out;
  out << "| method | failed at | kind | trials |\n|---|---|---|---:|\n";
  for (const auto& m : methods) {
    std::map<std::pair<std::string, std::string>, int> counts;
    for (const auto& r : results)
      if (r.method == m && !r.stage.empty()) ++counts[{r.stage, r.failure}];
    std::vector<std::pair<std::pair<std::string, std::string>, int>> sorted(counts.begin(), counts.end());
    std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    if (sorted.empty()) out << "| " << m << " | - | none | 0 |\n";
    for (const auto& [key, n] : sorted) out << "| " << m << " | " << key.first << " | " << key.second << " | " << n << " |\n";
  }
  return out.str();
}

}  // namespace affctx::arm
