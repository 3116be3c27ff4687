// The line-based text files: CSV tables (core/csv_file.h, the paper's published tables and manipulation rows, a
// run's loss log), a UMD split file (datasets/split.h) and a joint trajectory (robot/driver.h). Errors name the
// file and the line.
#include "core/csv_file.h"
#include "datasets/split.h"
#include "eval/tables.h"
#include "robot/driver.h"
#include "tests/fuzz/fuzz_input.h"
#include "train/loss_log.h"
#include "trials/trial_report.h"

AFFCTX_FUZZ_TARGET(tables) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_table.csv");
  fuzz::expect_contract_on_file("read_csv_rows", file, [&] { read_csv_rows(file, "the table"); });
  fuzz::expect_contract_on_file("read_paper_tables", file, [&] { eval::read_paper_tables(file); });
  fuzz::expect_contract_on_file("read_paper_manipulation", file, [&] { arm::read_paper_manipulation(file); });
  fuzz::expect_contract_on_file("read_loss_log", file, [&] { train::read_loss_log(file); });
  static const std::set<std::string> known_tools{"knife_01", "knife_02", "cup_01", "spoon_03", "mug_10"};
  fuzz::expect_contract_on_file("read_split_file", file,
                                [&] { datasets::read_split_file(file.string(), known_tools); });
  fuzz::expect_contract_on_file("read_trajectory_lines", file, [&] { arm::read_trajectory_lines(file); });
}
