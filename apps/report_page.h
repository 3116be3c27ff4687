// The report page of a run and/or a trials folder (eval/run_report.h, trials/trial_page.h), as `affctx report`,
// `affctx eval` and `affctx trials` write it: the loss log's panels from train/, the paper's rows from the data
// installed with the binary, the trials' section from trials/.
#pragma once

#include <filesystem>
#include <iosfwd>

namespace affctx::apps {

struct ReportPaths {
  std::filesystem::path run;     // a training run folder; empty: none
  std::filesystem::path trials;  // an `affctx trials --out` folder; empty: none
  std::filesystem::path out;     // empty: RUN/report.html, else TRIALS/report.html
};

// Writes the page and returns where; prints "report: <path>" on `log` when given. Throws std::invalid_argument
// when neither folder is given, std::runtime_error naming the file on unreadable input.
std::filesystem::path write_report_page(const ReportPaths& paths, std::ostream* log = nullptr);

}  // namespace affctx::apps
