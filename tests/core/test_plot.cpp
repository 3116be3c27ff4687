// core/plot.h: the gnuplot script it writes (data, axes, escaping, thinning) and the figures gnuplot draws from it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/plot.h"

namespace affctx {
namespace {

namespace fs = std::filesystem;

struct ScratchFolder {
  fs::path path;
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "affctx_core_plot_XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

std::vector<PlotPanel> two_panels() {
  PlotPanel loss;
  loss.title = "rpn_cls \"raw\"";
  loss.x_label = "iteration";
  loss.log_y = true;
  PlotSeries raw{"raw", {}, {}, "#1f77b4", 1.0, true};
  for (int i = 1; i <= 10; ++i) {
    raw.x.push_back(i);
    raw.y.push_back(i == 4 ? std::nan("") : i == 6 ? -1.0 : 1.0 / i);  // a NaN and, on the log axis, a negative
  }
  loss.series.push_back(raw);
  PlotPanel empty;
  empty.title = "nothing yet";
  empty.series.push_back({"all NaN", {1, 2}, {std::nan(""), std::nan("")}});
  return {loss, empty};
}

TEST(Plot, ScriptHoldsTheDataWithGapsAndEscapesTitles) {
  const std::string script = gnuplot_script(two_panels(), {"/tmp/it's.svg"}, PlotFormat::Svg);
  EXPECT_NE(script.find("set terminal svg"), std::string::npos);
  EXPECT_NE(script.find("set output '/tmp/it''s.svg'"), std::string::npos) << script;
  EXPECT_NE(script.find("dynamic noenhanced"), std::string::npos) << "underscores must stay underscores";
  EXPECT_NE(script.find("set title \"rpn_cls \\\"raw\\\"\""), std::string::npos) << script;
  EXPECT_NE(script.find("set multiplot layout 1,2"), std::string::npos);
  EXPECT_NE(script.find("set logscale y"), std::string::npos);
  // The NaN and the negative value are gaps (blank lines), not points; the series is lightened (faint).
  EXPECT_EQ(script.find("nan"), std::string::npos);
  EXPECT_EQ(script.find("\n-1 "), std::string::npos);
  EXPECT_NE(script.find("3 0.333333333\n\n5 0.2\n\n7 "), std::string::npos) << script;
  EXPECT_EQ(script.find("#1f77b4"), std::string::npos);
  // The all-NaN panel is an empty frame that says so.
  EXPECT_NE(script.find("\"no data\""), std::string::npos);
  EXPECT_EQ(count_of(script, "<< EOD"), 1);
}

TEST(Plot, LongSeriesAreThinnedAndKeepTheirLastPoint) {
  PlotPanel panel;
  PlotSeries s;
  for (int i = 0; i < 10000; ++i) {
    s.x.push_back(i);
    s.y.push_back(i);
  }
  panel.series.push_back(s);
  PlotOptions options;
  options.max_points = 100;
  const std::string script = gnuplot_script({panel}, {"out.png"}, PlotFormat::Png, options);
  const size_t begin = script.find("<< EOD\n"), end = script.find("EOD\n", begin + 7);
  const std::string block = script.substr(begin + 7, end - begin - 7);
  EXPECT_LE(count_of(block, "\n"), 101);
  EXPECT_GE(count_of(block, "\n"), 90);
  EXPECT_NE(block.find("9999 9999\n"), std::string::npos);
  // A round x step that leaves room for the labels: 0, 5000 (not gnuplot's 1000, 2000, ... on a small panel).
  EXPECT_NE(script.find("set xtics 5000\n"), std::string::npos) << script.substr(script.find("EOD\nset grid"));
}

TEST(Plot, BadInputIsRefusedWithTheSeriesNamed) {
  EXPECT_THROW(gnuplot_script({}, {"x.svg"}, PlotFormat::Svg), std::invalid_argument);
  EXPECT_THROW(gnuplot_script(two_panels(), {"a.svg", "b.svg", "c.svg"}, PlotFormat::Svg), std::invalid_argument);
  PlotPanel panel;
  panel.title = "lr";
  panel.series.push_back({"short", {1, 2, 3}, {1, 2}});
  try {
    gnuplot_script({panel}, {"x.svg"}, PlotFormat::Svg);
    ADD_FAILURE() << "did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'short' of panel 'lr'"), std::string::npos) << e.what();
  }
}

TEST(Plot, GnuplotDrawsAnSvgWithEveryPanelAndAPng) {
  const std::vector<std::string> svg = plot_panels_svg(two_panels(), "loss");
  ASSERT_EQ(svg.size(), 2u) << "one SVG per panel";
  EXPECT_EQ(svg[0].rfind("<svg", 0), 0u) << "the <svg> element alone, ready for a page";
  EXPECT_NE(svg[0].find(">rpn_cls \"raw\"<"), std::string::npos) << "one text, no subscript";
  EXPECT_NE(svg[1].find("nothing yet"), std::string::npos);
  EXPECT_NE(svg[1].find("no data"), std::string::npos);
  // Ids are the panel's own: two figures on one page do not share gnuplot's names.
  EXPECT_NE(svg[0].find("id=\"loss0_gnuplot_canvas\""), std::string::npos);
  EXPECT_NE(svg[1].find("id=\"loss1_gnuplot_canvas\""), std::string::npos);
  EXPECT_EQ(svg[1].find("id=\"gnuplot_canvas\""), std::string::npos);

  ScratchFolder dir;
  const fs::path png = dir.path / "figure.png";
  PlotOptions options;
  options.width = 640;
  options.panel_height = 200;
  options.title = "two panels";
  plot_panels(two_panels(), png, PlotFormat::Png, options);
  const std::string bytes = read_bytes(png);
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  // The IHDR chunk: width and height, big-endian, at bytes 16 and 20.
  auto be32 = [&](size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
  };
  EXPECT_EQ(be32(16), 640u);
  EXPECT_EQ(be32(20), 200u + 30u);
  // Nothing else is left beside it (the temporary was renamed into place).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
}

TEST(Plot, AMissingGnuplotIsNamedWithItsPackageAndLeavesTheOldFigure) {
  ScratchFolder dir;
  const fs::path png = dir.path / "loss.png";
  std::ofstream(png) << "old figure";
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", dir.path.c_str(), 1);
  bool threw = false;
  try {
    plot_panels(two_panels(), png, PlotFormat::Png);
  } catch (const PlotError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_TRUE(threw);
  EXPECT_EQ(read_bytes(png), "old figure");
}

TEST(Plot, RunningMeanSkipsNonFiniteValues) {
  const std::vector<double> mean = running_mean({1, 3, std::nan(""), 5, 7}, 2);
  EXPECT_DOUBLE_EQ(mean[0], 1);
  EXPECT_DOUBLE_EQ(mean[1], 2);
  EXPECT_DOUBLE_EQ(mean[2], 3);  // the window holds 3 and the NaN
  EXPECT_DOUBLE_EQ(mean[3], 5);  // the NaN and 5
  EXPECT_DOUBLE_EQ(mean[4], 6);
  EXPECT_TRUE(std::isnan(running_mean({std::nan("")}, 3)[0]));
}

}  // namespace
}  // namespace affctx
