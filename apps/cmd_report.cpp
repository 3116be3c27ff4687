// affctx report [RUN] [--trials DIR] [--out FILE]: one self-contained HTML page of a run (and/or of trials).
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "apps/report_page.h"

namespace affctx::apps {
namespace {

struct ReportArgs {
  std::string run, trials, out;
};

Registration report_command("report", "One HTML page of a run: facts, training curves, scores, gallery, trials",
                            [](CLI::App& sub) {
  auto args = std::make_shared<ReportArgs>();
  sub.add_option("run", args->run, "training run folder (config.yaml, loss.csv, run.json, eval/)")
      ->check(CLI::ExistingDirectory);
  sub.add_option("--trials", args->trials, "an `affctx trials --out` folder to add (tables, failures, pictures)")
      ->check(CLI::ExistingDirectory);
  sub.add_option("--out", args->out, "the page (default: RUN/report.html, or DIR/report.html for trials alone)");
  sub.callback([args] { write_report_page({args->run, args->trials, args->out}, &std::cout); });
});

}  // namespace
}  // namespace affctx::apps
