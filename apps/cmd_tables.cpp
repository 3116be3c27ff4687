// `affctx tables --runs DIR... [--format md|latex] [--aggregate-seeds] [--table KEY...]`: the paper's three vision
// tables with the published rows above the rows of the given evaluated runs (DIR/eval/scores.json, see
// eval/report.h), one row per run or, with --aggregate-seeds, one mean ± std row per configuration.
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "apps/data_dir.h"
#include "eval/aggregate.h"
#include "eval/tables.h"

namespace affctx::apps {
namespace {

struct TablesOptions {
  std::vector<std::string> runs;
  std::string format = "md";
  std::string data_dir;
  bool aggregate_seeds = false;
  std::vector<std::string> tables;
};

Registration tables_command("tables", "regenerate the paper's three vision tables from evaluated runs", [](CLI::App& sub) {
  auto opt = std::make_shared<TablesOptions>();
  sub.add_option("--runs", opt->runs, "evaluated run folders (each holding eval/scores.json)")->required();
  sub.add_option("--format", opt->format, "md or latex")->check(CLI::IsMember({"md", "markdown", "latex"}));
  sub.add_option("--data-dir", opt->data_dir, "folder holding paper_tables.csv (default: installed with affctx)");
  sub.add_flag("--aggregate-seeds", opt->aggregate_seeds,
               "one row per configuration: mean ± sample std over the runs that differ only in their seed");
  sub.add_option("--table", opt->tables, "only these tables: fmeasure, ranked, ablation (repeatable; default all)")
      ->check(CLI::IsMember(eval::table_keys()));
  sub.callback([opt] {
    const auto format = eval::parse_table_format(opt->format);
    const std::filesystem::path data_dir = published_data_dir(opt->data_dir);
    const auto published = eval::read_paper_tables(data_dir / "paper_tables.csv");
    std::vector<eval::EvaluatedRun> runs;
    for (const auto& dir : opt->runs) runs.push_back(eval::read_evaluated_run(dir));
    std::cout << (opt->aggregate_seeds
                      ? eval::render_seed_tables(published, eval::group_seeds(runs), format, opt->tables)
                      : eval::render_tables(published, runs, format, opt->tables));
  });
});

}  // namespace
}  // namespace affctx::apps
