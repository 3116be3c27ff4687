// The manipulation trials on a report page (eval/run_report.h): the trial tables and the failures table as
// `affctx trials` wrote them (DIR/tables.md, DIR/failures.md), and one picture per kind of failure (the first trial
// of each method, stage and kind in DIR/trials.jsonl that has a picture), so that a reader sees what "wrong-object"
// or "collision-bowl" looked like.
#pragma once

#include <filesystem>

#include "eval/run_report.h"

namespace affctx::arm {

// Throws std::runtime_error naming the file (and line) when DIR is not a trials folder or trials.jsonl is corrupt.
eval::ReportSection trials_report_section(const std::filesystem::path& trials_dir);

}  // namespace affctx::arm
