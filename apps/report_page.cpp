#include "apps/report_page.h"

#include <ostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "apps/data_dir.h"
#include "core/json_file.h"
#include "eval/run_report.h"
#include "eval/tables.h"
#include "train/loss_log.h"
#include "train/loss_plot.h"
#include "trials/trial_page.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

// The training curves of RUN/loss.csv; the images/s panel needs the images per row, which RUN/run.json has.
void add_training_curves(const fs::path& run, eval::RunReportInput& input) {
  const fs::path csv = run / "loss.csv";
  if (!fs::exists(csv)) return;
  const train::LossTable table = train::read_loss_log(csv);
  if (table.iterations.empty()) {
    input.training_note = csv.string() + " has no rows yet.";
    return;
  }
  train::LossPlotOptions options;
  const fs::path run_json = run / "run.json";
  if (fs::exists(run_json)) {
    const nlohmann::json facts = read_json_file(run_json, "run facts");
    if (facts.contains("effective_batch") && facts["effective_batch"].is_number())
      options.images_per_iteration = facts["effective_batch"].get<double>();
  }
  input.training_panels = train::loss_panels(table, options);
  input.training_note = std::to_string(table.iterations.size()) + " iterations from " + csv.string() +
                        "; faint: each iteration, bold: the mean of the last " +
                        std::to_string(options.smooth_window) + "; a panel is on a log axis where its values (5th to "
                        "95th percentile) span more than two decades.";
  if (options.images_per_iteration <= 0) input.training_note += " No images/s panel: run.json is missing.";
}

}  // namespace

fs::path write_report_page(const ReportPaths& paths, std::ostream* log) {
  if (paths.run.empty() && paths.trials.empty())
    throw std::invalid_argument("report: give a run folder, a trials folder (--trials), or both");
  eval::RunReportInput input;
  input.run_dir = paths.run;
  if (!paths.run.empty()) {
    add_training_curves(paths.run, input);
    input.published = eval::read_paper_tables(published_data_dir() / "paper_tables.csv");
  }
  if (!paths.trials.empty()) input.extra_sections.push_back(arm::trials_report_section(paths.trials));
  const fs::path out = !paths.out.empty() ? paths.out : (!paths.run.empty() ? paths.run : paths.trials) / "report.html";
  eval::write_report(eval::run_report_html(input), out);
  if (log) *log << "report: " << out.string() << "\n";
  return out;
}

}  // namespace affctx::apps
