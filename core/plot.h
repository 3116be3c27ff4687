// Line plots as small multiples, drawn by gnuplot (Debian's gnuplot-nox): one panel per quantity, each with its
// own y axis (linear or log), its round ticks and its legend. A PNG holds the panels laid out on a grid (for a
// file viewer); for a page, each panel is an SVG of its own (text, crisp at any zoom) that the page lays out.
// gnuplot runs as a child process on a script with inline data blocks; nothing is drawn by hand here.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace affctx {

// gnuplot is missing or failed; the message says which, with the package to install.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlotSeries {
  std::string label;           // legend entry; empty: none
  std::vector<double> x, y;    // same length; non-finite points (and non-positive ones on a log axis) are gaps
  std::string colour = "#1f77b4";
  double width = 1.5;          // line width in points
  bool faint = false;          // drawn light and thin beneath the others (raw values under their running mean)
  bool steps = false;          // a histogram's outline (x: the bins' centres, y: their counts)
};

struct PlotPanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_y = false;
  double x_min = 0, x_max = 0;  // the x range; equal: gnuplot's own from the data
  double x_tick = 0;            // the step between x ticks; 0: gnuplot's choice
  std::vector<PlotSeries> series;
};

enum class PlotFormat { Svg, Png };

struct PlotOptions {
  int width = 1200;            // pixels of the whole figure
  int panel_height = 260;      // pixels per row of panels
  int columns = 3;             // panels per row (fewer when there are fewer panels)
  std::string title;           // above the grid; empty: none
  size_t max_points = 1500;    // longer series are thinned to about this many points (every k-th, last kept)
};

// The gnuplot script, data included: for one output, the panels on a grid in `outputs[0]`; for one output per
// panel, panel k alone in `outputs[k]` (each options.width / options.columns wide). Exposed for tests.
std::string gnuplot_script(const std::vector<PlotPanel>& panels, const std::vector<std::filesystem::path>& outputs,
                           PlotFormat format, const PlotOptions& options = {});

// Draws the panels into `path` (atomically: a reader sees the old figure or the new one). Throws
// std::invalid_argument for no panels or a series whose x and y differ in length, PlotError when gnuplot is not
// installed or fails (its own message included), std::runtime_error naming the file when it cannot be written.
void plot_panels(const std::vector<PlotPanel>& panels, const std::filesystem::path& path, PlotFormat format,
                 const PlotOptions& options = {});

// One SVG element per panel (no XML declaration), for a page to lay out; every id inside panel k starts with
// `id_prefix` + k, so that several figures can share a page. Throws as plot_panels does.
std::vector<std::string> plot_panels_svg(const std::vector<PlotPanel>& panels, const std::string& id_prefix,
                                         const PlotOptions& options = {});

// The trailing running mean over `window` values (non-finite values skipped; NaN where the window has none).
std::vector<double> running_mean(const std::vector<double>& values, int window);

}  // namespace affctx
