// One page per run (`affctx report`, also written by `affctx eval`): what a person looks at first after a run.
//
//   the run        its facts (RUN/run.json: when, how long, ranks, images/s, the machine) and its config, collapsed
//   training       the curves (loss terms, gradient norm, learning rate, images/s) as small multiples
//   evaluation     the per-affordance table under the paper's rows (and the ranked one for ranked variants), the
//                  detection accuracy of class-aware runs, and each affordance's per-frame score distribution
//   gallery        each affordance's best, median and worst test frame (RUN/eval/gallery.json)
//   + sections other folders add (the manipulation trials: trials/trial_page.h)
//
// Whatever a run folder lacks (no evaluation yet, no gallery, gnuplot missing) becomes a line saying so and what to
// run, never a failed page. The page is one self-contained file (eval/html_page.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/plot.h"
#include "eval/tables.h"

namespace affctx::eval {

struct ReportSection {
  std::string id;       // a plain word: the anchor
  std::string heading;
  std::string html;     // escaped by its maker
};

struct RunReportInput {
  std::filesystem::path run_dir;              // empty: a page of extra sections only
  std::vector<PlotPanel> training_panels;     // the loss log's panels (train/loss_plot.h); empty: no loss log
  std::string training_note;                  // a line under the curves (rows, smoothing), or why there are none
  std::vector<PublishedRow> published;        // the paper's rows (paper_tables.csv) above the run's
  std::vector<ReportSection> extra_sections;  // after the run's own
};

// The page's HTML. Throws std::runtime_error naming the file when a file the run has is unreadable (a corrupt
// scores.json), never for a file the run does not have.
std::string run_report_html(const RunReportInput& input);

// The sections of one run, for a page that also holds others.
std::vector<ReportSection> run_sections(const RunReportInput& input);

// Writes `html` to `path` atomically (a reader never sees half a page).
void write_report(const std::string& html, const std::filesystem::path& path);

}  // namespace affctx::eval
