// `affctx trials` end to end with the ground truth as the detector: the task table, one record and picture per
// trial, the table files; without a method to run it says what to give.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

TEST(TrialsCommand, RunsTheTaskTableWithTheTruth) {
  train::TempDir dir;  // per process and test: two suites running at once do not share it
  const fs::path out = dir / "trials";
  const auto r = testing::run_affctx("trials --ground-truth --scenario task --trials 1 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| hammer | grasp+pound | 10 | 8 | 8 |"), std::string::npos) << r.output;
  std::ifstream jsonl(out / "trials.jsonl");
  int lines = 0;
  for (std::string line; std::getline(jsonl, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["scenario"], "task");
    EXPECT_TRUE(fs::exists(out / j["picture"].get<std::string>()));
    ++lines;
  }
  EXPECT_EQ(lines, 4);
  EXPECT_TRUE(fs::exists(out / "tables.md"));
  EXPECT_TRUE(fs::exists(out / "tables.tex"));
  // Progress over the scenes (plain lines off a terminal), and at the end where the outputs are.
  EXPECT_TRUE(std::regex_search(r.output, std::regex("(^|\n)it 4/4 [0-9.e+]+ img/s ETA 00:00"))) << r.output;
  EXPECT_NE(r.output.find("-> " + out.string() + "/ (tables.md, tables.tex, failures.md, trials.jsonl, pictures/)"),
            std::string::npos)
      << r.output;
  const auto none = testing::run_affctx("trials --scenario task");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.output.find("--ground-truth"), std::string::npos) << none.output;
}

}  // namespace
}  // namespace affctx::apps
