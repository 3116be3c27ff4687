// Training curves as small multiples (core/plot.h, drawn by gnuplot): one panel per loss term, the gradient norm,
// the learning rate and the speed, each with its raw values faint and their running mean bold, on its own axis.
// The same panels go into loss.png (written atomically at every checkpoint) and into a run's report page.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/plot.h"
#include "train/loss_log.h"

namespace affctx {
namespace train {

struct LossPlotOptions {
  int smooth_window = 20;          // iterations in the trailing running mean; 1 draws the raw values only
  double images_per_iteration = 0;  // images per row over all ranks, for the images/s panel (0: no such panel)
  std::string title = "training";
  PlotOptions plot;                 // figure size and grid
};

// The panels for `table`: each loss term ("total" and "grad_norm" included), the learning rate and, with
// images_per_iteration, images/s from the rows' seconds. A panel goes to a log axis when its positive values
// span more than two decades. Throws std::invalid_argument for a table without terms.
std::vector<PlotPanel> loss_panels(const LossTable& table, const LossPlotOptions& options = {});

// Draws loss_panels(table) into a PNG. Throws std::invalid_argument for an empty table, PlotError when gnuplot is
// missing or fails, std::runtime_error naming the file when it cannot be written.
void plot_losses(const LossTable& table, const std::filesystem::path& png_path, const LossPlotOptions& options = {});

// Reads a loss log (train/loss_log.h) and plots it.
void plot_loss_log(const std::filesystem::path& csv_path, const std::filesystem::path& png_path,
                   const LossPlotOptions& options = {});

}  // namespace train
}  // namespace affctx
