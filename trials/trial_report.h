// The manipulation trials' tables in the paper's layout: per experiment class, one row per object (seen: per
// object and instance), Perc / Plan / Act successes out of the trials for the paper's published method and for each
// method run here, as Markdown and LaTeX; and the failure kinds that stopped the trials.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "trials/trials.h"

namespace affctx::arm {

// A published row (eval/data/paper_manipulation.csv: table, object, similar, affordance, method, perception,
// plan, act).
struct PaperTrialRow {
  std::string table, object, similar, affordance, method;
  int perception = 0, plan = 0, act = 0;
};
// Reads the CSV ('#' lines are comments, the first other line the header). Throws std::runtime_error naming the
// file and line for a missing file, a short line or a count that is not a number in 0..10.
std::vector<PaperTrialRow> read_paper_manipulation(const std::filesystem::path& file);

struct StageCounts {
  int trials = 0, perception = 0, plan = 0, act = 0;
};

// The counts of one case (TrialCase::id) and method over the results.
StageCounts count_stages(const std::vector<TrialResult>& results, const std::string& case_id, const std::string& method);

enum class TableFormat { kMarkdown, kLatex };

// The tables of every scenario present in `results`, cases in trial_cases order, methods in `methods` order, the
// paper's rows (matched by table, object, similar) first. A row without a published number shows "-".
std::string trial_tables(const std::vector<TrialResult>& results, const std::vector<std::string>& methods,
                         const std::vector<PaperTrialRow>& paper, TableFormat format);

// Per method and stage, the failure kinds with their counts, most frequent first (Markdown).
std::string failure_table(const std::vector<TrialResult>& results, const std::vector<std::string>& methods);

}  // namespace affctx::arm
