#include "datasets/stats.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <sstream>

#include "core/progress.h"
#include "datasets/frame_io.h"

namespace affctx::datasets {

SideStats compute_side_stats(const UmdDataset& dataset, std::ostream* log) {
  SideStats stats;
  stats.side = side_name(dataset.options().side);
  stats.frames_per_category.assign(umd_categories().size(), 0);
  const int n = static_cast<int>(dataset.size());
  std::vector<std::array<float, 7>> present(n);
  std::vector<std::string> errors(n);
  std::unique_ptr<Progress> progress;
  if (log) {
    *log << "checking the " << n << " frames of the " << stats.side << " side\n";
    ProgressOptions p;
    p.total_iterations = n;
    p.log_every = 200;
    progress = std::make_unique<Progress>(*log, p);
  }
  int checked = 0;
  auto last_checked = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n; ++i) {
    const FrameRecord& record = dataset.frame(i);
    try {
      const RawFrame raw = read_raw_frame(frame_paths(dataset.root(), record.tool, record.frame),
                                          dataset.options().expected_width, dataset.options().expected_height);
      present[i] = attributes_present(raw.label);
    } catch (const BadFrameError& e) {
      errors[i] = e.what();
    }
    if (progress) {
      // From whichever thread checked the frame, timed since the last one: img/s is all the threads' rate.
#pragma omp critical(stats_progress)
      {
        const auto now = std::chrono::steady_clock::now();
        progress->update(++checked, {}, std::nan(""), std::chrono::duration<double>(now - last_checked).count());
        last_checked = now;
      }
    }
  }
  if (progress) progress->finish();
  for (int i = 0; i < n; ++i) {
    if (!errors[i].empty()) {
      if (!dataset.options().skip_bad) throw std::runtime_error(errors[i]);
      stats.bad.push_back(errors[i]);
      dataset.record_bad_frame(errors[i]);
      continue;
    }
    ++stats.frames;
    ++stats.frames_per_category[dataset.frame(i).category_index];
    for (int a = 0; a < 7; ++a) stats.frames_per_affordance[a] += present[i][a] > 0 ? 1 : 0;
  }
  return stats;
}

std::string format_stats(const std::vector<SideStats>& sides) {
  std::ostringstream out;
  char cell[64];
  const auto row = [&](const std::string& name, const std::vector<int>& values) {
    std::snprintf(cell, sizeof(cell), "  %-20s", name.c_str());
    out << cell;
    int total = 0;
    for (int v : values) {
      std::snprintf(cell, sizeof(cell), "%8d", v);
      out << cell;
      total += v;
    }
    std::snprintf(cell, sizeof(cell), "%8d\n", total);
    out << cell;
  };
  const auto header = [&](const std::string& title) {
    std::snprintf(cell, sizeof(cell), "%-22s", title.c_str());
    out << cell;
    for (const auto& side : sides) {
      std::snprintf(cell, sizeof(cell), "%8s", side.side.c_str());
      out << cell;
    }
    out << "   total\n";
  };
  header("Frames per category");
  const auto& categories = umd_categories();
  for (size_t c = 0; c < categories.size(); ++c) {
    std::vector<int> values;
    for (const auto& side : sides) values.push_back(side.frames_per_category[c]);
    row(categories[c].name, values);
  }
  std::vector<int> totals;
  for (const auto& side : sides) totals.push_back(side.frames);
  row("all", totals);
  header("Images per affordance");
  for (int a = 0; a < 7; ++a) {
    std::vector<int> values;
    for (const auto& side : sides) values.push_back(side.frames_per_affordance[a]);
    row(affordance_names()[a + 1], values);
  }
  for (const auto& side : sides) {
    if (!side.bad.empty()) out << side.side << ": " << side.bad.size() << " bad frame(s) skipped\n";
    for (const auto& message : side.bad) out << "  " << message << "\n";
  }
  return out.str();
}

}  // namespace affctx::datasets
