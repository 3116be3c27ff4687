#include "eval/tables.h"

#include <nlohmann/json.hpp>

#include "core/csv_file.h"
#include "core/table_text.h"
#include "datasets/provenance.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace affctx::eval {
namespace {

constexpr int kPublishedColumns = 13;  // table,method,attention,attribute,7 scores,average,source

// A laid-out table, format-neutral: the renderers below only decide the punctuation.
struct Layout {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> published, ours;
  std::vector<std::string> notes;  // note i belongs to our row marked [i + 1]
};

std::string to_markdown(const Layout& t) {
  std::ostringstream md;
  md << "### " << t.title << "\n\n|";
  for (const auto& h : t.header) md << " " << h << " |";
  md << "\n|";
  for (size_t i = 0; i < t.header.size(); ++i) {
    const bool mark_column = t.header[i] == "Attention" || t.header[i] == "Attribute";
    md << (i == 0 ? "---|" : mark_column ? ":---:|" : "---:|");
  }
  md << "\n";
  for (const auto* rows : {&t.published, &t.ours}) {
    for (const auto& row : *rows) {
      md << "|";
      for (const auto& cell : row) md << " " << cell << " |";
      md << "\n";
    }
  }
  if (!t.notes.empty()) md << "\n";
  for (size_t i = 0; i < t.notes.size(); ++i) md << "[" << i + 1 << "] " << t.notes[i] << "  \n";
  md << "\n";
  return md.str();
}

std::string to_latex(const Layout& t) {
  std::ostringstream tex;
  tex << "% \\checkmark needs \\usepackage{amssymb}\n"
      << "\\begin{table}[t]\n\\centering\n\\caption{" << latex_escape(t.title) << "}\n\\begin{tabular}{l|"
      << std::string(t.header.size() - 1, 'c') << "}\n\\hline\n";
  auto emit = [&](const std::vector<std::string>& row) {
    for (size_t i = 0; i < row.size(); ++i) tex << (i ? " & " : "") << row[i];
    tex << " \\\\\n";
  };
  std::vector<std::string> header;
  for (const auto& h : t.header) header.push_back(latex_escape(h));
  emit(header);
  tex << "\\hline\n";
  for (const auto& row : t.published) emit(row);
  if (!t.ours.empty()) tex << "\\hline\n";
  for (const auto& row : t.ours) emit(row);
  tex << "\\hline\n\\end{tabular}\n";
  if (!t.notes.empty()) tex << "\\par\\vspace{2pt}\\footnotesize\n";
  for (size_t i = 0; i < t.notes.size(); ++i) {
    tex << "$^{" << i + 1 << "}$ " << latex_escape(t.notes[i]) << (i + 1 < t.notes.size() ? "\\\\\n" : "\n");
  }
  tex << "\\end{table}\n\n";
  return tex.str();
}

std::string format_ours(const std::optional<double>& v, TableFormat format) {
  if (!v) return format == TableFormat::latex ? "--" : "–";
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << *v;
  return s.str();
}

std::string mark(const std::string& yes_no, TableFormat format) {
  if (yes_no == "yes") return format == TableFormat::latex ? "\\checkmark" : "✓";
  return "";
}

// paper_tables.csv's `table` key, the paper's caption, and whether the table has the ablation's columns.
struct TableSpec {
  const char* key;
  const char* title;
  bool ablation;
};
constexpr TableSpec kTables[] = {
    {"fmeasure", "Affordance Segmentation Performance On UMD Dataset (novel category)", false},
    {"ranked", "Affordance Ranking Performance", false},
    {"ablation", "Ablation Study", true},
};

const nlohmann::json& require_key(const nlohmann::json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::runtime_error(where + ": missing key \"" + key + "\"");
  }
  return object.at(key);
}

std::string require_string(const nlohmann::json& object, const std::string& key, const std::string& where) {
  const auto& v = require_key(object, key, where);
  if (!v.is_string()) throw std::runtime_error(where + ": key \"" + key + "\" must be a string");
  return v.get<std::string>();
}

// {"grasp": x|null, ..., "average": x|null} -> scores, average.
std::pair<AffordanceScores, std::optional<double>> read_score_table(const nlohmann::json& j, const std::string& key,
                                                                  const std::string& where) {
  const auto& table = require_key(j, key, where);
  AffordanceScores scores;
  std::optional<double> average;
  auto read = [&](const std::string& name) -> std::optional<double> {
    const auto& v = require_key(table, name, where + " \"" + key + "\"");
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) throw std::runtime_error(where + ": \"" + key + "." + name + "\" must be a number or null");
    const double x = v.get<double>();
    if (!(x >= 0.0 && x <= 1.0)) {
      throw std::runtime_error(where + ": \"" + key + "." + name + "\" = " + std::to_string(x) +
                               " is not a score in [0, 1]");
    }
    return x;
  };
  for (int a = 0; a < kNumAffordances; ++a) scores[a] = read(std::string(affordance_keys()[a]));
  average = read("average");
  return {scores, average};
}

}  // namespace

std::vector<PublishedRow> read_paper_tables(const std::filesystem::path& csv_path) {
  std::vector<PublishedRow> rows;
  for (const CsvRow& csv : read_csv_rows(csv_path, "the published tables")) {
    const std::string& where = csv.where;
    const std::vector<std::string>& f = csv.fields;
    if (static_cast<int>(f.size()) != kPublishedColumns) {
      throw std::runtime_error(where + ": expected " + std::to_string(kPublishedColumns) + " columns, found " +
                               std::to_string(f.size()));
    }
    PublishedRow row;
    row.table = f[0];
    row.method = f[1];
    row.attention = f[2];
    row.attribute = f[3];
    bool known = false;
    for (const auto& spec : kTables) known = known || row.table == spec.key;
    if (!known) throw std::runtime_error(where + ": unknown table \"" + row.table + "\"");
    for (int i = 0; i <= kNumAffordances; ++i) {
      const std::string& cell = f[4 + i];
      size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cell.size() || cell.empty() || !(value >= 0.0 && value <= 1.0)) {
        throw std::runtime_error(where + ": score \"" + cell + "\" is not a number in [0, 1]");
      }
      row.scores[i] = cell;
    }
    row.source = f[12];
    rows.push_back(std::move(row));
  }
  return rows;
}

EvaluatedRun read_evaluated_run(const std::filesystem::path& run_dir) {
  const std::filesystem::path path = run_dir / "eval" / "scores.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string() + " (is " + run_dir.string() + " evaluated?)");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": invalid JSON: " + e.what());
  }
  const std::string where = path.string();
  EvaluatedRun run;
  run.dir = run_dir;
  run.method = require_string(j, "method", where);
  const auto& data = require_key(j, "data", where);
  run.data_kind = require_string(data, "kind", where + " \"data\"");
  if (!datasets::is_data_kind(run.data_kind)) {
    throw std::runtime_error(where + ": \"data.kind\" must be \"umd\", \"umd_format\" or \"synthetic\", got \"" + run.data_kind + "\"");
  }
  run.split = require_string(data, "split", where + " \"data\"");
  run.side = require_string(data, "side", where + " \"data\"");
  if (j.contains("images") && j["images"].is_number_unsigned()) run.images = j["images"].get<size_t>();
  if (j.contains("legacy_umd_averaging") && j["legacy_umd_averaging"].is_boolean()) {
    run.legacy_umd_averaging = j["legacy_umd_averaging"].get<bool>();
  }
  if (j.contains("variant")) {
    const auto& variant = j["variant"];
    if (!variant.is_object()) throw std::runtime_error(where + ": \"variant\" must be an object");
    for (auto [key, field] : {std::pair{"attention", &run.attention}, std::pair{"attribute", &run.attribute}}) {
      if (!variant.contains(key)) continue;
      if (!variant[key].is_boolean()) throw std::runtime_error(where + ": \"variant." + key + "\" must be a boolean");
      *field = variant[key].get<bool>();
    }
    nlohmann::json identity = variant;  // the paths differ from seed to seed; what they point at is compared below
    identity.erase("config");
    identity.erase("weights");
    run.variant_key = identity.dump();
  }
  if (j.contains("training")) {
    const auto& training = j["training"];
    const std::string at = where + " \"training\"";
    if (training.contains("seed")) {
      if (!training["seed"].is_number_unsigned()) throw std::runtime_error(at + ": \"seed\" must be a whole number");
      run.seed = training["seed"].get<uint64_t>();
    }
    if (training.contains("config_fingerprint")) run.config_fingerprint = require_string(training, "config_fingerprint", at);
  }
  std::tie(run.fmeasure, run.fmeasure_average) = read_score_table(j, "fmeasure", where);
  if (j.contains("ranked")) {
    auto [scores, average] = read_score_table(j, "ranked", where);
    run.ranked = scores;
    run.ranked_average = average;
  }
  return run;
}

TableFormat parse_table_format(const std::string& name) {
  if (name == "md" || name == "markdown") return TableFormat::markdown;
  if (name == "latex" || name == "tex") return TableFormat::latex;
  throw std::invalid_argument("unknown table format \"" + name + "\" (use md or latex)");
}

const std::vector<std::string>& table_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& spec : kTables) k.emplace_back(spec.key);
    return k;
  }();
  return keys;
}

std::string data_note(const EvaluatedRun& run) {
  std::ostringstream note;
  note << "computed on " << datasets::data_kind_words(run.data_kind) << " data, " << run.split
       << " split, " << run.side << " side, " << run.images << " images"
       << (run.legacy_umd_averaging ? ", legacy UMD-script averaging" : "");
  return note.str();
}

std::string render_rows(const std::vector<PublishedRow>& published, const std::vector<OurRow>& rows,
                        TableFormat format, const std::vector<std::string>& only) {
  for (const auto& key : only) {
    if (std::find(table_keys().begin(), table_keys().end(), key) == table_keys().end())
      throw std::invalid_argument("unknown table \"" + key + "\" (use fmeasure, ranked or ablation)");
  }
  std::string out;
  for (const auto& spec : kTables) {
    if (!only.empty() && std::find(only.begin(), only.end(), spec.key) == only.end()) continue;
    Layout t;
    t.title = spec.title;
    t.header.push_back("Method");
    if (spec.ablation) {
      t.header.push_back("Attention");
      t.header.push_back("Attribute");
    }
    for (const auto& name : affordance_names()) t.header.push_back(std::string(name));
    t.header.push_back("Average");
    const auto method_cell = [&](const std::string& m) { return format == TableFormat::latex ? latex_escape(m) : m; };

    for (const auto& row : published) {
      if (row.table != spec.key) continue;
      std::vector<std::string> cells{method_cell(row.method)};
      if (spec.ablation) {
        cells.push_back(mark(row.attention, format));
        cells.push_back(mark(row.attribute, format));
      }
      cells.insert(cells.end(), row.scores.begin(), row.scores.end());
      t.published.push_back(std::move(cells));
    }
    for (const auto& row : rows) {
      const bool is_ranked = std::string(spec.key) == "ranked";
      if (is_ranked && !row.ranked) continue;
      if (spec.ablation && !(row.attention && row.attribute)) continue;
      t.notes.push_back(row.note);
      const std::string marker = format == TableFormat::latex ? "$^{" + std::to_string(t.notes.size()) + "}$"
                                                              : " [" + std::to_string(t.notes.size()) + "]";
      std::vector<std::string> cells{method_cell(row.method) + marker};
      if (spec.ablation) {
        cells.push_back(mark(*row.attention ? "yes" : "no", format));
        cells.push_back(mark(*row.attribute ? "yes" : "no", format));
      }
      const auto& scores = is_ranked ? *row.ranked : row.fmeasure;
      cells.insert(cells.end(), scores.begin(), scores.end());
      t.ours.push_back(std::move(cells));
    }
    out += format == TableFormat::latex ? to_latex(t) : to_markdown(t);
  }
  return out;
}

std::string render_tables(const std::vector<PublishedRow>& published, const std::vector<EvaluatedRun>& runs,
                          TableFormat format, const std::vector<std::string>& only) {
  std::vector<OurRow> rows;
  for (const auto& run : runs) {
    OurRow row;
    row.method = run.method + " (ours)";
    row.attention = run.attention;
    row.attribute = run.attribute;
    row.note = run.dir.string() + ": " + data_note(run);
    for (int a = 0; a < kNumAffordances; ++a) row.fmeasure[a] = format_ours(run.fmeasure[a], format);
    row.fmeasure[kNumAffordances] = format_ours(run.fmeasure_average, format);
    if (run.ranked) {
      row.ranked.emplace();
      for (int a = 0; a < kNumAffordances; ++a) (*row.ranked)[a] = format_ours((*run.ranked)[a], format);
      (*row.ranked)[kNumAffordances] = format_ours(run.ranked_average, format);
    }
    rows.push_back(std::move(row));
  }
  return render_rows(published, rows, format, only);
}

std::filesystem::path find_data_dir(const std::vector<std::filesystem::path>& candidates) {
  std::string tried;
  for (const auto& dir : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(dir / "paper_tables.csv", ec)) return dir;
    tried += "\n  " + dir.string();
  }
  throw std::runtime_error("paper_tables.csv not found; looked in:" + tried);
}

}  // namespace affctx::eval
