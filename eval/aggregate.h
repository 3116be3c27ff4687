// Seed sweeps: evaluated runs of one configuration trained with different seeds, summarised per affordance and
// for the average as mean ± sample standard deviation over the seeds (what scripts/ablation.sh prints through
// `affctx tables --aggregate-seeds`).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "eval/protocol.h"
#include "eval/tables.h"

namespace affctx::eval {

// One cell of a seed group: the mean and the sample standard deviation (divisor n - 1) of the seeds that have a
// score there. mean is empty when none has; stddev is empty when fewer than two have.
struct SeedStatistic {
  std::optional<double> mean;
  std::optional<double> stddev;
  int count = 0;
};

// Skips empty values (an affordance absent from the evaluated side has no score, not 0).
SeedStatistic summarize_seeds(const std::vector<std::optional<double>>& values);

using SeedStatistics = std::array<SeedStatistic, kNumAffordances + 1>;  // grasp .. wrap_grasp, average

// The runs of one configuration and their statistics. Every run of a group has the same method, variant
// (attention, attribute, mask loss, ...), data kind, split, side, averaging and config fingerprint.
struct SeedGroup {
  std::vector<EvaluatedRun> runs;  // in the order given
  SeedStatistics fmeasure;
  std::optional<SeedStatistics> ranked;  // only when every run of the group is ranked
};

// Groups runs by configuration, the groups in the order of their first run. Runs evaluated before scores.json
// recorded a config fingerprint are grouped by method, variant and data alone. Throws std::runtime_error naming
// both folders when two runs of one group were trained with the same seed (one seed would count twice).
std::vector<SeedGroup> group_seeds(const std::vector<EvaluatedRun>& runs);

// The three tables as render_tables lays them out, one row per group: "mean ± std" in each cell (the mean alone
// for a single seed), with a note listing the group's folders, seeds and data. `only` as in render_tables.
std::string render_seed_tables(const std::vector<PublishedRow>& published, const std::vector<SeedGroup>& groups,
                               TableFormat format, const std::vector<std::string>& only = {});

}  // namespace affctx::eval
