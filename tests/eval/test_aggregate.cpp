// Seed sweeps (aggregate.h): statistics, grouping of fixture runs (scores.json written here), the mean ± std
// tables, and `affctx tables --aggregate-seeds` through the built executable.
#include <gtest/gtest.h>

#include "tests/run_affctx.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eval/aggregate.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("affctx_aggregate_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct FixtureRun {
  std::string method = "Obj-wise";
  bool attention = false, attribute = false;
  std::string kind = "synthetic";
  std::optional<uint64_t> seed;
  std::string fingerprint;  // empty: no "training" block, as in runs evaluated before it existed
  std::array<std::optional<double>, kNumAffordances> fmeasure{};
  std::optional<double> average;
  bool ranked = false;
};

// Writes dir/eval/scores.json in the layout of report.h and returns dir.
fs::path write_scores(const fs::path& dir, const FixtureRun& r) {
  nlohmann::json j = {{"format", "affctx-eval-1"},
                      {"method", r.method},
                      {"variant",
                       {{"attention", r.attention},
                        {"attribute", r.attribute},
                        {"mask_loss", "ce"},
                        {"config", (dir / "config.yaml").string()},
                        {"weights", (dir / "weights.h5").string()}}},
                      {"data", {{"kind", r.kind}, {"split", "category"}, {"side", "test"}}},
                      {"images", 12},
                      {"legacy_umd_averaging", false}};
  nlohmann::json table = nlohmann::json::object();
  for (int a = 0; a < kNumAffordances; ++a) {
    const std::string key(affordance_keys()[a]);
    table[key] = r.fmeasure[a] ? nlohmann::json(*r.fmeasure[a]) : nlohmann::json(nullptr);
  }
  table["average"] = r.average ? nlohmann::json(*r.average) : nlohmann::json(nullptr);
  j["fmeasure"] = table;
  if (r.ranked) j["ranked"] = table;
  if (r.seed || !r.fingerprint.empty()) {
    j["training"] = nlohmann::json::object();
    if (r.seed) j["training"]["seed"] = *r.seed;
    if (!r.fingerprint.empty()) j["training"]["config_fingerprint"] = r.fingerprint;
  }
  fs::create_directories(dir / "eval");
  std::ofstream(dir / "eval" / "scores.json") << j.dump(2);
  return dir;
}

// grasp and average set, the other affordances absent (null), like a dataset with grasp only.
FixtureRun grasp_run(const std::string& fingerprint, uint64_t seed, double grasp) {
  FixtureRun r;
  r.fingerprint = fingerprint;
  r.seed = seed;
  r.fmeasure[0] = grasp;
  r.average = grasp;
  return r;
}

std::vector<PublishedRow> published_rows() {
  return read_paper_tables(fs::path(AFFCTX_SOURCE_DIR) / "eval" / "data" / "paper_tables.csv");
}

TEST(SeedStatistics, MeanAndSampleStandardDeviation) {
  const SeedStatistic s = summarize_seeds({0.5, 0.7, 0.9});
  ASSERT_TRUE(s.mean && s.stddev);
  EXPECT_EQ(s.count, 3);
  EXPECT_NEAR(*s.mean, 0.7, 1e-15);
  EXPECT_NEAR(*s.stddev, 0.2, 1e-15);  // sqrt((0.04 + 0 + 0.04) / (3 - 1)): the n - 1 divisor

  const SeedStatistic with_gap = summarize_seeds({0.2, std::nullopt, 0.4});
  EXPECT_EQ(with_gap.count, 2);
  EXPECT_NEAR(*with_gap.mean, 0.3, 1e-15);
  EXPECT_NEAR(*with_gap.stddev, std::sqrt(0.02), 1e-15);

  const SeedStatistic single = summarize_seeds({0.25});
  EXPECT_EQ(*single.mean, 0.25);
  EXPECT_FALSE(single.stddev) << "one seed has no spread to report";

  const SeedStatistic none = summarize_seeds({std::nullopt, std::nullopt});
  EXPECT_FALSE(none.mean);
  EXPECT_EQ(none.count, 0);

  const SeedStatistic equal = summarize_seeds({0.1 + 1e-9, 0.1 + 1e-9, 0.1 + 1e-9});
  EXPECT_EQ(*equal.stddev, 0.0);
}

TEST(SeedGroups, ReadsTheTrainingBlock) {
  const fs::path dir = write_scores(fresh_dir("read"), grasp_run("00ff00ff00ff00ff", 7, 0.5));
  const EvaluatedRun run = read_evaluated_run(dir);
  EXPECT_EQ(run.seed, std::optional<uint64_t>(7));
  EXPECT_EQ(run.config_fingerprint, "00ff00ff00ff00ff");
  EXPECT_EQ(run.variant_key.find("weights.h5"), std::string::npos) << "paths differ per seed: " << run.variant_key;
  EXPECT_NE(run.variant_key.find("\"mask_loss\":\"ce\""), std::string::npos) << run.variant_key;

  nlohmann::json bad;
  std::ifstream(dir / "eval" / "scores.json") >> bad;
  bad["training"]["seed"] = "one";
  std::ofstream(dir / "eval" / "scores.json") << bad.dump();
  try {
    read_evaluated_run(dir);
    FAIL() << "a string seed accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scores.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"seed\""), std::string::npos) << e.what();
  }
}

TEST(SeedGroups, GroupsByConfigurationInOrderOfFirstRun) {
  const fs::path root = fresh_dir("group");
  FixtureRun attribute_run = grasp_run("bbbb", 1, 0.8);
  attribute_run.method = "Obj-wise+attribute";
  attribute_run.attribute = true;
  FixtureRun other_data = grasp_run("aaaa", 3, 0.1);
  other_data.kind = "umd";  // same config, other data: never averaged with the synthetic runs
  const std::vector<EvaluatedRun> runs{
      read_evaluated_run(write_scores(root / "a1", grasp_run("aaaa", 1, 0.5))),
      read_evaluated_run(write_scores(root / "b1", attribute_run)),
      read_evaluated_run(write_scores(root / "a2", grasp_run("aaaa", 2, 0.7))),
      read_evaluated_run(write_scores(root / "a3", grasp_run("aaaa", 3, 0.9))),
      read_evaluated_run(write_scores(root / "c3", grasp_run("cccc", 3, 0.3))),  // another config (e.g. paper scale)
      read_evaluated_run(write_scores(root / "u3", other_data)),
  };
  const std::vector<SeedGroup> groups = group_seeds(runs);
  ASSERT_EQ(groups.size(), 4u);
  ASSERT_EQ(groups[0].runs.size(), 3u);
  EXPECT_EQ(groups[0].runs[0].dir, root / "a1");
  EXPECT_EQ(groups[0].runs[2].dir, root / "a3");
  EXPECT_EQ(groups[1].runs.size(), 1u);
  EXPECT_EQ(groups[1].runs[0].method, "Obj-wise+attribute");
  EXPECT_EQ(groups[2].runs[0].dir, root / "c3");
  EXPECT_EQ(groups[3].runs[0].data_kind, "umd");

  const SeedStatistic& grasp = groups[0].fmeasure[0];
  EXPECT_NEAR(*grasp.mean, 0.7, 1e-12);
  EXPECT_NEAR(*grasp.stddev, 0.2, 1e-12);
  EXPECT_NEAR(*groups[0].fmeasure[kNumAffordances].mean, 0.7, 1e-12) << "the average column";
  EXPECT_FALSE(groups[0].fmeasure[1].mean) << "cut has no score in any seed";
  EXPECT_FALSE(groups[0].ranked);
}

TEST(SeedGroups, OldRunsWithoutFingerprintGroupByVariant) {
  const fs::path root = fresh_dir("old");
  FixtureRun attention_run = grasp_run("", 1, 0.4);
  attention_run.seed.reset();
  attention_run.method = "Obj-wise+attention";
  attention_run.attention = true;
  FixtureRun plain1 = grasp_run("", 1, 0.2), plain2 = grasp_run("", 2, 0.4);
  plain1.seed.reset();
  plain2.seed.reset();
  const auto groups = group_seeds({read_evaluated_run(write_scores(root / "p1", plain1)),
                                   read_evaluated_run(write_scores(root / "att", attention_run)),
                                   read_evaluated_run(write_scores(root / "p2", plain2))});
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].runs.size(), 2u);
  EXPECT_NEAR(*groups[0].fmeasure[0].mean, 0.3, 1e-12);
}

TEST(SeedGroups, RejectsTheSameSeedTwice) {
  const fs::path root = fresh_dir("twice");
  const auto first = read_evaluated_run(write_scores(root / "run_x", grasp_run("aaaa", 4, 0.5)));
  const auto second = read_evaluated_run(write_scores(root / "run_y", grasp_run("aaaa", 4, 0.6)));
  try {
    group_seeds({first, second});
    FAIL() << "seed 4 counted twice";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run_x"), std::string::npos) << what;
    EXPECT_NE(what.find("run_y"), std::string::npos) << what;
  }
  // The same seed in different configurations is the normal case of a sweep.
  EXPECT_EQ(group_seeds({first, read_evaluated_run(write_scores(root / "run_z", grasp_run("bbbb", 4, 0.6)))}).size(),
            2u);
}

// Two seeds of Obj-wise and one of AffContext (ranked), as the ablation script gives them.
std::vector<SeedGroup> sweep_fixture(const fs::path& root) {
  FixtureRun a1 = grasp_run("aaaa", 1, 0.5), a2 = grasp_run("aaaa", 2, 0.7);
  a1.fmeasure[1] = 0.25;
  a2.fmeasure[1] = 0.75;
  FixtureRun full = grasp_run("ffff", 1, 0.6);
  full.method = "AffContext";
  full.attention = full.attribute = true;
  full.ranked = true;
  return group_seeds({read_evaluated_run(write_scores(root / "obj_wise" / "seed1", a1)),
                      read_evaluated_run(write_scores(root / "obj_wise" / "seed2", a2)),
                      read_evaluated_run(write_scores(root / "affcontext" / "seed1", full))});
}

TEST(SeedTables, RendersMeanPlusMinusStdUnderThePublishedRows) {
  const fs::path root = fresh_dir("render");
  const auto groups = sweep_fixture(root);
  const std::string md = render_seed_tables(published_rows(), groups, TableFormat::markdown);
  const size_t ranked_at = md.find("Affordance Ranking Performance");
  const size_t ablation_at = md.find("Ablation Study");
  ASSERT_NE(ablation_at, std::string::npos);
  ASSERT_LT(ranked_at, ablation_at);
  const std::string ablation = md.substr(ablation_at), ranked = md.substr(ranked_at, ablation_at - ranked_at);

  // grasp 0.5, 0.7 -> 0.600 ± 0.141; cut 0.25, 0.75 -> 0.500 ± 0.354; scoop absent; average as grasp.
  const std::string obj_wise = "| Obj-wise (ours, 2 seeds) [1] |  |  | 0.600 ± 0.141 | 0.500 ± 0.354 | – |";
  EXPECT_NE(ablation.find(obj_wise), std::string::npos) << ablation;
  EXPECT_NE(ablation.find("| – | 0.600 ± 0.141 |\n"), std::string::npos) << "the average column\n" << ablation;
  EXPECT_NE(ablation.find("| AffContext (ours, 1 seed) [2] | ✓ | ✓ | 0.600 | – |"), std::string::npos) << ablation;
  EXPECT_LT(ablation.find("| AffContext | ✓ | ✓ | 0.60 | 0.37 |"), ablation.find(obj_wise)) << "published first";
  const std::string note1 = "[1] " + (root / "obj_wise" / "seed1").string() + ", " +
                            (root / "obj_wise" / "seed2").string() +
                            ": mean and sample standard deviation over 2 seeds (1, 2); computed on synthetic data, "
                            "category split, test side, 12 images";
  EXPECT_NE(ablation.find(note1), std::string::npos) << ablation;
  EXPECT_NE(ablation.find("[2] " + (root / "affcontext" / "seed1").string() + ": 1 seed (1); computed on"),
            std::string::npos)
      << ablation;
  // Only the ranked group enters the ranked table, as note [1] there.
  EXPECT_NE(ranked.find("| AffContext (ours, 1 seed) [1] | 0.600 |"), std::string::npos) << ranked;
  EXPECT_EQ(ranked.find("Obj-wise (ours"), std::string::npos);

  const std::string only = render_seed_tables(published_rows(), groups, TableFormat::markdown, {"ablation"});
  EXPECT_EQ(only.find("Affordance Segmentation Performance"), std::string::npos);
  EXPECT_EQ(only.find("Affordance Ranking Performance"), std::string::npos);
  EXPECT_EQ(only, md.substr(ablation_at - 4)) << "the ablation table alone, as it is among the three";
  EXPECT_THROW(render_seed_tables(published_rows(), groups, TableFormat::markdown, {"ablations"}),
               std::invalid_argument);

  const std::string tex = render_seed_tables(published_rows(), groups, TableFormat::latex, {"ablation"});
  EXPECT_NE(tex.find("Obj-wise (ours, 2 seeds)$^{1}$ &  &  & $0.600 \\pm 0.141$ & $0.500 \\pm 0.354$ & -- &"),
            std::string::npos)
      << tex;
  EXPECT_EQ(tex.find("±"), std::string::npos) << "LaTeX gets \\pm, not the UTF-8 sign";
}

std::string run_command(const std::string& args, int* status) {
  const testing::Outcome outcome = testing::run_affctx(args);
  *status = outcome.exit_code;
  return outcome.output;
}

TEST(SeedTables, TablesCommandAggregatesSeeds) {
  const fs::path root = fresh_dir("cmd");
  sweep_fixture(root);
  const std::string runs = " --runs " + (root / "obj_wise" / "seed1").string() + " " +
                           (root / "obj_wise" / "seed2").string() + " " + (root / "affcontext" / "seed1").string();
  int status = 0;
  const std::string md = run_command("tables --aggregate-seeds --table ablation" + runs, &status);
  EXPECT_EQ(status, 0) << md;
  EXPECT_EQ(md.find("### Ablation Study"), 0u) << md;
  EXPECT_NE(md.find("| Obj-wise (ours, 2 seeds) [1] |  |  | 0.600 ± 0.141 |"), std::string::npos) << md;
  const std::string plain = run_command("tables --table ablation" + runs, &status);
  EXPECT_EQ(status, 0) << plain;
  EXPECT_NE(plain.find("| Obj-wise (ours) [2] |  |  | 0.700 |"), std::string::npos) << "one row per run without the flag\n"
                                                                                  << plain;
  const std::string bad = run_command("tables --table ablations" + runs, &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("ablations"), std::string::npos) << bad;
  const std::string twice = run_command("tables --aggregate-seeds --runs " + (root / "obj_wise" / "seed1").string() +
                                            " " + (root / "obj_wise" / "seed1").string(),
                                        &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(twice.find("same seed"), std::string::npos) << twice;
}

}  // namespace
}  // namespace affctx::eval
