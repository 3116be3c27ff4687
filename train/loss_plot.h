// Loss curves as a PNG: one faint line per term with its smoothed running mean drawn over it, axes with ticks,
// a legend, optionally a log-scale y axis. Drawn with OpenCV and written atomically, so a viewer that reloads the
// file while the run redraws it never sees half an image.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "train/loss_log.h"

namespace affctx {
namespace train {

struct LossPlotOptions {
  int width = 1000;
  int height = 600;
  bool log_y = true;      // non-positive values are left out on a log axis
  int smooth_window = 20;  // iterations in the trailing running mean; 1 draws the raw values only
  std::string title = "training loss";
};

// Plots every term of `table` (non-finite values are skipped) against the iteration. Throws std::runtime_error
// naming the file when it cannot be written, std::invalid_argument for an empty table.
void plot_losses(const LossTable& table, const std::filesystem::path& png_path, const LossPlotOptions& options = {});

// Reads a loss log (train/loss_log.h) and plots it.
void plot_loss_log(const std::filesystem::path& csv_path, const std::filesystem::path& png_path,
                   const LossPlotOptions& options = {});

}  // namespace train
}  // namespace affctx
