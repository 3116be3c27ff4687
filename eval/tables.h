// The paper's three vision tables, regenerated: the published rows (paper_tables.csv, installed with the
// binary) above the rows of evaluated runs (DIR/eval/scores.json, see report.h), in Markdown or LaTeX.
#pragma once

#include <array>
#include <cstdint>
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
  // From scores.json's "training" block (absent in runs evaluated before it existed): the training seed and the
  // fingerprint of the seedless config (train::config_fingerprint).
  std::optional<uint64_t> seed;
  std::string config_fingerprint;
  std::string variant_key;  // "variant" without its file paths (config, weights), as compact JSON
};

// Reads run_dir/eval/scores.json. Throws std::runtime_error naming the file and the key on a missing file,
// invalid JSON, a missing or mistyped key, or a score outside [0, 1].
EvaluatedRun read_evaluated_run(const std::filesystem::path& run_dir);

enum class TableFormat { markdown, latex };
TableFormat parse_table_format(const std::string& name);  // "md" | "markdown" | "latex"; throws otherwise

// The table keys of paper_tables.csv, in the paper's order: "fmeasure", "ranked", "ablation".
const std::vector<std::string>& table_keys();

// The three tables, in the paper's order and column layout, published rows first, then one row per run with a
// numbered note saying which data (real UMD, UMD-format or synthetic), split and side it was computed on. only: the table
// keys to render (empty: all three); throws std::invalid_argument on an unknown key.
std::string render_tables(const std::vector<PublishedRow>& published, const std::vector<EvaluatedRun>& runs,
                          TableFormat format, const std::vector<std::string>& only = {});

// One of our rows with its cells already formatted for `format`: what render_tables and render_seed_tables
// (aggregate.h) lay out under the published rows.
struct OurRow {
  std::string method;                        // e.g. "AffContext (ours)"; the note's marker is appended
  std::optional<bool> attention, attribute;  // the row enters the ablation table only with both
  std::array<std::string, kNumAffordances + 1> fmeasure;               // grasp .. wrap_grasp, average
  std::optional<std::array<std::string, kNumAffordances + 1>> ranked;  // the ranked table's row, if any
  std::string note;
};
std::string render_rows(const std::vector<PublishedRow>& published, const std::vector<OurRow>& rows,
                        TableFormat format, const std::vector<std::string>& only = {});

// "computed on synthetic data, category split, test side, N images": the provenance part of a row's note.
std::string data_note(const EvaluatedRun& run);

// The first folder among candidates that holds paper_tables.csv; throws std::runtime_error listing them all.
std::filesystem::path find_data_dir(const std::vector<std::filesystem::path>& candidates);

}  // namespace affctx::eval
