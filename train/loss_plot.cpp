#include "train/loss_plot.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.h"

namespace affctx {
namespace train {
namespace {

// A qualitative palette (Tableau 10, BGR) so neighbouring terms are easy to tell apart.
const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
                               {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};

cv::Scalar lighten(const cv::Scalar& color) {
  return cv::Scalar(255 - (255 - color[0]) * 0.35, 255 - (255 - color[1]) * 0.35, 255 - (255 - color[2]) * 0.35);
}

// Trailing mean over the last `window` finite values at each point (NaN where there are none yet).
std::vector<double> running_mean(const std::vector<double>& values, int window) {
  std::vector<double> out(values.size(), std::nan(""));
  for (size_t i = 0; i < values.size(); ++i) {
    const size_t start = i + 1 >= static_cast<size_t>(window) ? i + 1 - static_cast<size_t>(window) : 0;
    double sum = 0.0;
    int count = 0;
    for (size_t j = start; j <= i; ++j) {
      if (std::isfinite(values[j])) {
        sum += values[j];
        ++count;
      }
    }
    if (count > 0) out[i] = sum / count;
  }
  return out;
}

std::string tick_label(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", value);
  return text;
}

}  // namespace

void plot_losses(const LossTable& table, const std::filesystem::path& png_path, const LossPlotOptions& options) {
  if (table.terms.empty() || table.iterations.empty())
    throw std::invalid_argument("loss plot: nothing to plot for " + png_path.string());
  const bool log_y = options.log_y;
  auto usable = [log_y](double v) { return std::isfinite(v) && (!log_y || v > 0.0); };

  std::vector<std::vector<double>> smoothed;
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const std::vector<double>& values : table.values) {
    smoothed.push_back(running_mean(values, std::max(1, options.smooth_window)));
    for (double v : values)
      if (usable(v)) {
        y_min = std::min(y_min, v);
        y_max = std::max(y_max, v);
      }
  }
  if (!std::isfinite(y_min)) {  // nothing drawable: an empty frame still tells the user the run is alive
    y_min = log_y ? 0.1 : 0.0;
    y_max = 1.0;
  }
  auto to_axis = [log_y](double v) { return log_y ? std::log10(v) : v; };
  double lo = to_axis(y_min), hi = to_axis(y_max);
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  const double x_lo = static_cast<double>(table.iterations.front());
  double x_hi = static_cast<double>(table.iterations.back());
  if (x_hi <= x_lo) x_hi = x_lo + 1.0;

  cv::Mat image(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 200, top = 40, bottom = 50;
  const cv::Rect plot(left, top, options.width - left - right, options.height - top - bottom);
  if (plot.width < 50 || plot.height < 50) throw std::invalid_argument("loss plot: image too small");
  auto px = [&](double x) { return plot.x + (x - x_lo) / (x_hi - x_lo) * plot.width; };
  auto py = [&](double y) { return plot.y + plot.height - (to_axis(y) - lo) / (hi - lo) * plot.height; };
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;

  // Axes and ticks.
  const int ticks = 5;
  for (int i = 0; i <= ticks; ++i) {
    const double axis_value = lo + (hi - lo) * i / ticks;
    const double value = log_y ? std::pow(10.0, axis_value) : axis_value;
    const int y = static_cast<int>(std::lround(plot.y + plot.height - double(i) / ticks * plot.height));
    cv::line(image, {plot.x, y}, {plot.x + plot.width, y}, grid, 1);
    cv::putText(image, tick_label(value), {8, y + 5}, font, 0.45, black, 1, cv::LINE_AA);
    const double iteration = x_lo + (x_hi - x_lo) * i / ticks;
    const int x = static_cast<int>(std::lround(px(iteration)));
    cv::line(image, {x, plot.y + plot.height}, {x, plot.y + plot.height + 5}, black, 1);
    cv::putText(image, tick_label(iteration), {x - 15, plot.y + plot.height + 22}, font, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, plot, black, 1);
  cv::putText(image, "iteration", {plot.x + plot.width / 2 - 35, options.height - 8}, font, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(image, options.title + (log_y ? " (log scale)" : ""), {plot.x, 25}, font, 0.6, black, 1,
              cv::LINE_AA);

  // Curves: raw values faint, running mean bold, both clipped to the plot area.
  cv::Mat area = image(plot);
  const cv::Point offset(plot.x, plot.y);
  auto draw_series = [&](const std::vector<double>& values, const cv::Scalar& color, int thickness) {
    bool have_previous = false;
    cv::Point previous;
    for (size_t i = 0; i < values.size(); ++i) {
      if (!usable(values[i])) {
        have_previous = false;
        continue;
      }
      const cv::Point point(static_cast<int>(std::lround(px(double(table.iterations[i])))),
                            static_cast<int>(std::lround(py(values[i]))));
      if (have_previous) cv::line(area, previous - offset, point - offset, color, thickness, cv::LINE_AA);
      previous = point;
      have_previous = true;
    }
  };
  for (size_t t = 0; t < table.terms.size(); ++t) {
    const cv::Scalar color = kPalette[t % (sizeof(kPalette) / sizeof(kPalette[0]))];
    if (options.smooth_window > 1) draw_series(table.values[t], lighten(color), 1);
    draw_series(options.smooth_window > 1 ? smoothed[t] : table.values[t], color, 2);
    const int y = plot.y + 15 + static_cast<int>(t) * 22;
    cv::line(image, {plot.x + plot.width + 12, y - 4}, {plot.x + plot.width + 40, y - 4}, color, 3, cv::LINE_AA);
    cv::putText(image, table.terms[t], {plot.x + plot.width + 46, y}, font, 0.45, black, 1, cv::LINE_AA);
  }

  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error(png_path.string() + ": cannot encode the PNG");
  write_file_atomically(png_path, std::string(png.begin(), png.end()));
}

void plot_loss_log(const std::filesystem::path& csv_path, const std::filesystem::path& png_path,
                   const LossPlotOptions& options) {
  plot_losses(read_loss_log(csv_path), png_path, options);
}

}  // namespace train
}  // namespace affctx
