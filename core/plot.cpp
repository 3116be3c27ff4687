#include "core/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"

extern char** environ;

namespace affctx {
namespace {

// A double-quoted gnuplot string (the terminals are noenhanced, so '_' in a title stays an underscore).
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

// A single-quoted gnuplot string: no escapes inside, a quote is doubled (file names).
std::string single_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// "#rrggbb" -> the same hue mixed with white, for the faint raw curve under its running mean.
std::string lightened(const std::string& colour) {
  if (colour.size() != 7 || colour[0] != '#') return colour;
  std::ostringstream out;
  out << '#' << std::hex << std::setfill('0');
  for (int k = 0; k < 3; ++k) {
    const int c = std::stoi(colour.substr(1 + 2 * k, 2), nullptr, 16);
    out << std::setw(2) << (c + (255 - c) * 3 / 5);
  }
  return out.str();
}

bool drawable(double y, bool log_y) { return std::isfinite(y) && (!log_y || y > 0.0); }

// A round step (1, 2 or 5 times a power of ten) that cuts `span` into at most `ticks` intervals: gnuplot's own
// choice crowds a small panel's x axis ("500 1000150020002500").
double round_step(double span, int ticks) {
  if (!(span > 0)) return 0;
  const double raw = span / ticks, power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) return m * power;
  return 10 * power;
}

// The x span of a panel's drawable points (0 when there are none).
double x_span(const PlotPanel& panel) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PlotSeries& s : panel.series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && drawable(s.y[i], panel.log_y)) {
        lo = std::min(lo, s.x[i]);
        hi = std::max(hi, s.x[i]);
      }
  return hi > lo ? hi - lo : 0;
}

// The series' points as a gnuplot data block; a blank line where a gap is (gnuplot breaks the line there).
// Returns false when nothing is drawable.
bool write_block(std::ostream& out, const std::string& name, const PlotSeries& s, bool log_y, size_t max_points) {
  const size_t n = s.x.size();
  const size_t step = max_points > 0 && n > max_points ? (n + max_points - 1) / max_points : 1;
  std::ostringstream block;
  block << std::setprecision(9);
  bool any = false, gap = false;
  for (size_t i = 0; i < n; ++i) {
    if (i % step != 0 && i + 1 != n) continue;
    if (!std::isfinite(s.x[i]) || !drawable(s.y[i], log_y)) {
      gap = true;
      continue;
    }
    if (gap && any) block << "\n";
    gap = false;
    block << s.x[i] << ' ' << s.y[i] << "\n";
    any = true;
  }
  if (!any) return false;
  out << name << " << EOD\n" << block.str() << "EOD\n";
  return true;
}

// Runs `gnuplot script` with its output in `log`; returns the exit status (127: not started).
int run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string program = "gnuplot", file = script.string();
  char* argv[] = {program.data(), file.data(), nullptr};
  pid_t pid = 0;
  const int started = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// A scratch folder for the script and gnuplot's messages, removed when it goes out of scope.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "affctx_plot_XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw PlotError("plot: cannot make a temporary folder in " + pattern);
    path = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

}  // namespace

std::vector<double> running_mean(const std::vector<double>& values, int window) {
  const size_t w = static_cast<size_t>(std::max(1, window));
  std::vector<double> out(values.size(), std::nan(""));
  double sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) {
      sum += values[i];
      ++count;
    }
    if (i >= w && std::isfinite(values[i - w])) {
      sum -= values[i - w];
      --count;
    }
    if (count > 0) out[i] = sum / static_cast<double>(count);
  }
  return out;
}

namespace {

// The commands that draw one panel from its data blocks (an empty name: nothing drawable in that series).
void write_panel(std::ostream& gp, const PlotPanel& panel, const std::vector<std::string>& blocks) {
  gp << "set title " << quoted(panel.title) << " font \",11\"\n"
     << "set xlabel " << quoted(panel.x_label) << "\nset ylabel " << quoted(panel.y_label) << "\n"
     << (panel.log_y ? "set logscale y\n" : "unset logscale y\n");
  if (panel.x_max > panel.x_min)
    gp << "set xrange [" << panel.x_min << ":" << panel.x_max << "]\n";
  else
    gp << "set autoscale xfix\n";  // the data's own range, not stretched to the next tick
  const double x_step = panel.x_tick > 0 ? panel.x_tick : round_step(x_span(panel), 4);
  if (x_step > 0)
    gp << "set xtics " << x_step << "\n";
  else
    gp << "set xtics autofreq\n";
  std::vector<std::string> parts;
  // Faint series first, so the bold ones are drawn over them.
  for (int pass = 0; pass < 2; ++pass)
    for (size_t s = 0; s < panel.series.size(); ++s) {
      const PlotSeries& series = panel.series[s];
      if (blocks[s].empty() || series.faint != (pass == 0)) continue;
      std::ostringstream part;
      part << blocks[s] << " using 1:2 with " << (series.steps ? "histeps" : "lines") << " lc rgb "
           << quoted(series.faint ? lightened(series.colour) : series.colour) << " lw "
           << (series.faint ? std::min(series.width, 1.0) : series.width) << " "
           << (series.label.empty() ? std::string("notitle") : "title " + quoted(series.label));
      parts.push_back(part.str());
    }
  if (parts.empty()) {
    // Nothing drawable (no rows yet, every value NaN): an empty frame that says so, not a gnuplot error.
    gp << "set xrange [0:1]\nset yrange [0:1]\nunset logscale y\nset label 1 \"no data\" at 0.5,0.5 center\n"
       << "plot 1/0 notitle\nunset label 1\nset autoscale x\nset autoscale y\n";
    return;
  }
  gp << "plot ";
  for (size_t k = 0; k < parts.size(); ++k) gp << (k ? ", " : "") << parts[k];
  gp << "\n";
}

std::string terminal(PlotFormat format, int width, int height) {
  return format == PlotFormat::Svg
             ? "set terminal svg size " + std::to_string(width) + "," + std::to_string(height) +
                   " dynamic noenhanced font \"Helvetica,12\" background rgb \"white\"\n"
             : "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
                   " noenhanced font \"Sans,9\" background rgb \"white\"\n";
}

}  // namespace

std::string gnuplot_script(const std::vector<PlotPanel>& panels, const std::vector<std::filesystem::path>& outputs,
                           PlotFormat format, const PlotOptions& options) {
  if (panels.empty()) throw std::invalid_argument("plot: no panels to draw");
  const bool one_figure = outputs.size() == 1;
  if (!one_figure && outputs.size() != panels.size())
    throw std::invalid_argument("plot: " + std::to_string(outputs.size()) + " outputs for " +
                                std::to_string(panels.size()) + " panels (one, or one per panel)");
  const int columns = std::max(1, std::min<int>(options.columns, static_cast<int>(panels.size())));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  std::ostringstream gp;

  // Data first: gnuplot's inline blocks must exist before the plot that reads them.
  std::vector<std::vector<std::string>> blocks(panels.size());
  for (size_t p = 0; p < panels.size(); ++p) {
    blocks[p].resize(panels[p].series.size());
    for (size_t s = 0; s < panels[p].series.size(); ++s) {
      const PlotSeries& series = panels[p].series[s];
      if (series.x.size() != series.y.size())
        throw std::invalid_argument("plot: series '" + series.label + "' of panel '" + panels[p].title + "' has " +
                                    std::to_string(series.x.size()) + " x and " + std::to_string(series.y.size()) +
                                    " y values");
      const std::string name = "$p" + std::to_string(p) + "s" + std::to_string(s);
      if (write_block(gp, name, series, panels[p].log_y, options.max_points)) blocks[p][s] = name;
    }
  }
  gp << "set grid xtics ytics lc rgb \"#e0e0e0\" lw 1\nset border 3 lc rgb \"#606060\"\n"
     << "set tics nomirror out scale 0.6\nset key top right opaque samplen 1.5 spacing 1.0 font \",9\"\n"
     << "set format y \"%g\"\nset format x \"%g\"\n";
  if (one_figure) {
    const int height = rows * options.panel_height + (options.title.empty() ? 0 : 30);
    gp << terminal(format, options.width, height) << "set output " << single_quoted(outputs[0].string()) << "\n"
       << "set multiplot layout " << rows << "," << columns << " rowsfirst";
    if (!options.title.empty()) gp << " title " << quoted(options.title) << " font \",14\"";
    gp << "\nset lmargin 9\nset rmargin 2\n";
    for (size_t p = 0; p < panels.size(); ++p) write_panel(gp, panels[p], blocks[p]);
    gp << "unset multiplot\nset output\n";
  } else {
    gp << terminal(format, options.width / columns, options.panel_height);
    for (size_t p = 0; p < panels.size(); ++p) {
      gp << "set output " << single_quoted(outputs[p].string()) << "\n";
      write_panel(gp, panels[p], blocks[p]);
    }
    gp << "set output\n";
  }
  return gp.str();
}

namespace {

// Runs the script and checks that every output was written; PlotError with gnuplot's own words otherwise.
void draw(const std::string& script_text, const std::vector<std::filesystem::path>& outputs, const ScratchDir& scratch,
          const std::string& what) {
  const std::filesystem::path script = scratch.path / "figure.gp", log = scratch.path / "gnuplot.log";
  {
    std::ofstream out(script);
    out << script_text;
    if (!out) throw PlotError("plot: cannot write the gnuplot script " + script.string());
  }
  const int status = run_gnuplot(script, log);
  if (status == 127)
    throw PlotError("plot " + what + ": gnuplot is not installed (apt-get install gnuplot-nox, or "
                    "scripts/install_deps.sh)");
  bool written = status == 0;
  for (const std::filesystem::path& output : outputs)
    written = written && std::filesystem::exists(output) && std::filesystem::file_size(output) > 0;
  if (!written) {
    std::string messages = read_file_bytes(log, "gnuplot's messages");
    if (messages.size() > 2000) messages = messages.substr(0, 2000) + "...";
    throw PlotError("plot " + what + ": gnuplot failed (exit " + std::to_string(status) + "): " + messages);
  }
}

// gnuplot's ids (the canvas, each plot's group, the point symbols) made unique on a page.
std::string prefix_ids(std::string svg, const std::string& prefix) {
  for (const std::string& mark : {std::string("id=\""), std::string("id='"), std::string("href='#"),
                                  std::string("href=\"#"), std::string("url(#")}) {
    for (size_t at = svg.find(mark); at != std::string::npos; at = svg.find(mark, at + mark.size() + prefix.size())) {
      svg.insert(at + mark.size(), prefix);
    }
  }
  return svg;
}

}  // namespace

void plot_panels(const std::vector<PlotPanel>& panels, const std::filesystem::path& path, PlotFormat format,
                 const PlotOptions& options) {
  if (panels.empty()) throw std::invalid_argument("plot: no panels for " + path.string());
  ScratchDir scratch;
  write_atomically(path, [&](const std::filesystem::path& temp) {
    const std::filesystem::path output = std::filesystem::absolute(temp);
    draw(gnuplot_script(panels, {output}, format, options), {output}, scratch, path.string());
  });
}

std::vector<std::string> plot_panels_svg(const std::vector<PlotPanel>& panels, const std::string& id_prefix,
                                         const PlotOptions& options) {
  if (panels.empty()) throw std::invalid_argument("plot: no panels to draw");
  ScratchDir scratch;
  std::vector<std::filesystem::path> outputs;
  for (size_t p = 0; p < panels.size(); ++p) outputs.push_back(scratch.path / ("panel" + std::to_string(p) + ".svg"));
  draw(gnuplot_script(panels, outputs, PlotFormat::Svg, options), outputs, scratch,
       std::to_string(panels.size()) + " SVG panels");
  std::vector<std::string> svgs;
  for (size_t p = 0; p < outputs.size(); ++p) {
    const std::string text = read_file_bytes(outputs[p], "a drawn panel");
    // The <svg> element alone (no XML declaration), to sit inside a page.
    const size_t start = text.find("<svg");
    svgs.push_back(prefix_ids(start == std::string::npos ? text : text.substr(start),
                              id_prefix + std::to_string(p) + "_"));
  }
  return svgs;
}

}  // namespace affctx
