#include "eval/aggregate.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

namespace affctx::eval {
namespace {

// What the runs of one configuration share. The fingerprint alone would do for new runs; the rest keeps runs
// evaluated before it existed (empty fingerprint) from mixing variants or data.
std::string group_key(const EvaluatedRun& run) {
  std::ostringstream key;
  key << run.method << '\n'
      << run.variant_key << '\n'
      << run.data_kind << '\n'
      << run.split << '\n'
      << run.side << '\n'
      << run.legacy_umd_averaging << '\n'
      << run.config_fingerprint;
  return key.str();
}

SeedStatistics summarize_table(const std::vector<const AffordanceScores*>& scores,
                               const std::vector<const std::optional<double>*>& averages) {
  SeedStatistics stats;
  for (int a = 0; a < kNumAffordances; ++a) {
    std::vector<std::optional<double>> values;
    for (const auto* s : scores) values.push_back((*s)[a]);
    stats[a] = summarize_seeds(values);
  }
  std::vector<std::optional<double>> values;
  for (const auto* avg : averages) values.push_back(*avg);
  stats[kNumAffordances] = summarize_seeds(values);
  return stats;
}

std::string format_statistic(const SeedStatistic& s, TableFormat format) {
  const bool latex = format == TableFormat::latex;
  if (!s.mean) return latex ? "--" : "–";
  std::ostringstream cell;
  cell << std::fixed << std::setprecision(3);
  if (!s.stddev) {
    cell << *s.mean;
  } else if (latex) {
    cell << "$" << *s.mean << " \\pm " << *s.stddev << "$";
  } else {
    cell << *s.mean << " ± " << *s.stddev;
  }
  return cell.str();
}

std::string group_note(const SeedGroup& group) {
  std::ostringstream note;
  for (size_t i = 0; i < group.runs.size(); ++i) note << (i ? ", " : "") << group.runs[i].dir.string();
  const size_t n = group.runs.size();
  note << ": " << (n > 1 ? "mean and sample standard deviation over " : "") << n << (n == 1 ? " seed" : " seeds")
       << " (";
  for (size_t i = 0; i < n; ++i) {
    const auto& seed = group.runs[i].seed;
    note << (i ? ", " : "") << (seed ? std::to_string(*seed) : std::string("seed not recorded"));
  }
  note << "); " << data_note(group.runs.front());
  return note.str();
}

}  // namespace

SeedStatistic summarize_seeds(const std::vector<std::optional<double>>& values) {
  SeedStatistic s;
  double sum = 0.0;
  for (const auto& v : values) {
    if (!v) continue;
    sum += *v;
    ++s.count;
  }
  if (s.count == 0) return s;
  const double mean = sum / s.count;
  s.mean = mean;
  if (s.count >= 2) {
    double squares = 0.0;  // two passes: the one-pass formula cancels badly when the seeds agree closely
    for (const auto& v : values) {
      if (v) squares += (*v - mean) * (*v - mean);
    }
    s.stddev = std::sqrt(squares / (s.count - 1));
  }
  return s;
}

std::vector<SeedGroup> group_seeds(const std::vector<EvaluatedRun>& runs) {
  std::vector<SeedGroup> groups;
  std::map<std::string, size_t> index_of;
  for (const auto& run : runs) {
    const auto [it, added] = index_of.emplace(group_key(run), groups.size());
    if (added) groups.emplace_back();
    SeedGroup& group = groups[it->second];
    for (const auto& other : group.runs) {
      if (run.seed && other.seed && *run.seed == *other.seed) {
        throw std::runtime_error(other.dir.string() + " and " + run.dir.string() +
                                 " are the same configuration trained with the same seed (" +
                                 std::to_string(*run.seed) + "); give each seed once");
      }
    }
    group.runs.push_back(run);
  }
  for (auto& group : groups) {
    std::vector<const AffordanceScores*> scores, ranked;
    std::vector<const std::optional<double>*> averages, ranked_averages;
    for (const auto& run : group.runs) {
      scores.push_back(&run.fmeasure);
      averages.push_back(&run.fmeasure_average);
      if (run.ranked) {
        ranked.push_back(&*run.ranked);
        ranked_averages.push_back(&run.ranked_average);
      }
    }
    group.fmeasure = summarize_table(scores, averages);
    if (ranked.size() == group.runs.size()) group.ranked = summarize_table(ranked, ranked_averages);
  }
  return groups;
}

std::string render_seed_tables(const std::vector<PublishedRow>& published, const std::vector<SeedGroup>& groups,
                               TableFormat format, const std::vector<std::string>& only) {
  std::vector<OurRow> rows;
  for (const auto& group : groups) {
    if (group.runs.empty()) throw std::invalid_argument("render_seed_tables: a seed group without runs");
    const EvaluatedRun& first = group.runs.front();
    const size_t n = group.runs.size();
    OurRow row;
    row.method = first.method + " (ours, " + std::to_string(n) + (n == 1 ? " seed)" : " seeds)");
    row.attention = first.attention;
    row.attribute = first.attribute;
    row.note = group_note(group);
    for (int i = 0; i <= kNumAffordances; ++i) row.fmeasure[i] = format_statistic(group.fmeasure[i], format);
    if (group.ranked) {
      row.ranked.emplace();
      for (int i = 0; i <= kNumAffordances; ++i) (*row.ranked)[i] = format_statistic((*group.ranked)[i], format);
    }
    rows.push_back(std::move(row));
  }
  return render_rows(published, rows, format, only);
}

}  // namespace affctx::eval
