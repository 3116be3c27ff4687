// The paper's three vision tables, regenerated: the published rows (paper_tables.csv, installed with the
// binary) above the rows of evaluated runs (DIR/eval/scores.json, see report.h), in Markdown or LaTeX.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/protocol.h"

namespace affctx::eval {

// One line of paper_tables.csv. The scores keep the CSV's text so the published digits print as published.
struct PublishedRow {
  std::string table;      // "fmeasure", "ranked" or "ablation"
  std::string method;
  std::string attention;  // "yes", "no" or "" (not applicable)
  std::string attribute;
  std::array<std::string, kNumAffordances + 1> scores;  // grasp .. wrap_grasp, average
  std::string source;
};

// Reads paper_tables.csv ('#' lines are comments). Throws std::runtime_error naming the file and line on a
// missing file, a wrong column count, an unknown table or a score that is not a number.
std::vector<PublishedRow> read_paper_tables(const std::filesystem::path& csv_path);

// What `affctx tables` needs from one evaluated run.
struct EvaluatedRun {
  std::filesystem::path dir;
  std::string method;
  std::optional<bool> attention, attribute;  // from "variant"; a run enters the ablation table only with both
  std::string data_kind, split, side;
  size_t images = 0;
  bool legacy_umd_averaging = false;
  AffordanceScores fmeasure;
  std::optional<double> fmeasure_average;
  std::optional<AffordanceScores> ranked;  // only for ranked runs
  std::optional<double> ranked_average;
};

// Reads run_dir/eval/scores.json. Throws std::runtime_error naming the file and the key on a missing file,
// invalid JSON, a missing or mistyped key, or a score outside [0, 1].
EvaluatedRun read_evaluated_run(const std::filesystem::path& run_dir);

enum class TableFormat { markdown, latex };
TableFormat parse_table_format(const std::string& name);  // "md" | "markdown" | "latex"; throws otherwise

// The three tables, in the paper's order and column layout, published rows first, then one row per run with a
// numbered note saying which data (real UMD or synthetic), split and side it was computed on.
std::string render_tables(const std::vector<PublishedRow>& published, const std::vector<EvaluatedRun>& runs,
                          TableFormat format);

// The first folder among candidates that holds paper_tables.csv; throws std::runtime_error listing them all.
std::filesystem::path find_data_dir(const std::vector<std::filesystem::path>& candidates);

}  // namespace affctx::eval
