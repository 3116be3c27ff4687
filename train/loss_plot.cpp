#include "train/loss_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/statistics.h"

namespace affctx {
namespace train {
namespace {

// A qualitative palette (Tableau 10), one colour per panel.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

// More than two decades between the 5th and the 95th percentile of the positive values: a log axis reads better
// (a few near-zero outliers alone do not make one).
bool wants_log_axis(const std::vector<double>& values) {
  std::vector<double> positive;
  for (double v : values)
    if (std::isfinite(v) && v > 0) positive.push_back(v);
  if (positive.size() < 2) return false;
  return quantile(positive, 0.95) > 100.0 * quantile(positive, 0.05);
}

PlotPanel curve_panel(const std::string& title, const std::vector<double>& x, const std::vector<double>& y,
                      const std::string& colour, int smooth_window) {
  PlotPanel panel;
  panel.title = title;
  panel.x_label = "iteration";
  panel.log_y = wants_log_axis(y);
  if (smooth_window > 1) {
    panel.series.push_back({"raw", x, y, colour, 1.0, /*faint=*/true});
    panel.series.push_back({"mean of " + std::to_string(smooth_window), x, running_mean(y, smooth_window), colour,
                            2.0, false});
  } else {
    panel.series.push_back({"", x, y, colour, 1.5, false});
  }
  return panel;
}

}  // namespace

std::vector<PlotPanel> loss_panels(const LossTable& table, const LossPlotOptions& options) {
  if (table.terms.empty()) throw std::invalid_argument("loss plot: the table has no loss terms");
  const std::vector<double> x(table.iterations.begin(), table.iterations.end());
  std::vector<PlotPanel> panels;
  size_t colour = 0;
  auto next_colour = [&] { return kPalette[colour++ % (sizeof(kPalette) / sizeof(kPalette[0]))]; };
  for (size_t t = 0; t < table.terms.size(); ++t)
    panels.push_back(curve_panel(table.terms[t], x, table.values[t], next_colour(), options.smooth_window));
  panels.push_back(curve_panel("learning rate", x, table.lr, next_colour(), 1));
  if (options.images_per_iteration > 0) {
    std::vector<double> speed(table.seconds.size());
    for (size_t i = 0; i < speed.size(); ++i)
      speed[i] = table.seconds[i] > 0 ? options.images_per_iteration / table.seconds[i] : std::nan("");
    PlotPanel panel = curve_panel("images/s", x, speed, next_colour(), options.smooth_window);
    panel.log_y = false;  // speed is read on a linear axis: a 10% drop should look like one
    panels.push_back(panel);
  }
  return panels;
}

void plot_losses(const LossTable& table, const std::filesystem::path& png_path, const LossPlotOptions& options) {
  if (table.terms.empty() || table.iterations.empty())
    throw std::invalid_argument("loss plot: nothing to plot for " + png_path.string());
  PlotOptions plot = options.plot;
  plot.title = options.title + " (" + std::to_string(table.iterations.back()) + " iterations)";
  plot_panels(loss_panels(table, options), png_path, PlotFormat::Png, plot);
}

void plot_loss_log(const std::filesystem::path& csv_path, const std::filesystem::path& png_path,
                   const LossPlotOptions& options) {
  plot_losses(read_loss_log(csv_path), png_path, options);
}

}  // namespace train
}  // namespace affctx
