// Loss CSV: rows, flushing, resume truncation; the loss-curve PNG reads back with OpenCV.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "temp_dir.h"
#include "train/loss_log.h"
#include "train/loss_plot.h"

namespace affctx {
namespace train {
namespace {

TEST(LossLog, WritesHeaderAndFlushedRows) {
  TempDir dir;
  LossLog log(dir / "run/loss.csv", {"rpn_cls", "total"});
  log.append(1, {0.5, 1.5}, 0.001, 2.0);
  log.append(2, {0.25, 1.25}, 0.001, 1.0);
  // Read while the log is still open: rows must already be on disk.
  EXPECT_EQ(read_text(dir / "run/loss.csv"), "iteration,rpn_cls,total,lr,seconds\n1,0.5,1.5,0.001,2\n2,0.25,1.25,0.001,1\n");
  const LossTable table = read_loss_log(dir / "run/loss.csv");
  EXPECT_EQ(table.terms, (std::vector<std::string>{"rpn_cls", "total"}));
  EXPECT_EQ(table.iterations, (std::vector<int64_t>{1, 2}));
  EXPECT_DOUBLE_EQ(table.values[1][1], 1.25);
  EXPECT_THROW(log.append(3, {1.0}, 0.001, 1.0), std::invalid_argument);
}

TEST(LossLog, ResumeDropsRowsBeyondTheCheckpointAndAppends) {
  TempDir dir;
  {
    LossLog log(dir / "loss.csv", {"total"});
    for (int i = 1; i <= 7; ++i) log.append(i, {double(10 - i)}, 0.01, 1.0);
  }
  // The crash also left a half-written row.
  std::ofstream(dir / "loss.csv", std::ios::app) << "8,2.";
  {
    LossLog resumed(dir / "loss.csv", {"total"}, int64_t{5});
    resumed.append(6, {42.0}, 0.01, 1.0);
  }
  const LossTable table = read_loss_log(dir / "loss.csv");
  EXPECT_EQ(table.iterations, (std::vector<int64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(table.values[0].back(), 42.0);
  EXPECT_DOUBLE_EQ(table.values[0][4], 5.0);
  // Different columns cannot be resumed into.
  EXPECT_THROW(LossLog(dir / "loss.csv", {"other"}, int64_t{3}), std::runtime_error);
  // A fresh (non-resume) log replaces the file.
  LossLog fresh(dir / "loss.csv", {"total"});
  EXPECT_TRUE(read_loss_log(dir / "loss.csv").iterations.empty());
}

TEST(LossLog, MalformedLogNamesFileAndLine) {
  TempDir dir;
  write_text(dir / "bad.csv", "iteration,total,lr,seconds\n1,x,0.1,1\n2,1,0.1,1\n");
  const std::string message = error_of<std::runtime_error>([&] { read_loss_log(dir / "bad.csv"); });
  EXPECT_NE(message.find("bad.csv:2"), std::string::npos) << message;
  write_text(dir / "nohead.csv", "a,b\n");
  EXPECT_THROW(read_loss_log(dir / "nohead.csv"), std::runtime_error);
}

TEST(LossPlot, OnePanelPerTermPlusLearningRateAndSpeed) {
  LossTable table;
  table.terms = {"rpn_cls", "bbox", "total"};
  table.values.resize(3);
  for (int i = 1; i <= 300; ++i) {
    table.iterations.push_back(i);
    table.values[0].push_back(1.0 / i + 0.01 * (i % 7));
    table.values[1].push_back(0.5 * std::exp(-i / 20.0));  // falls through six decades: a log axis
    // One outlier near zero does not make a log axis.
    table.values[2].push_back(i == 50 ? std::nan("") : i == 60 ? 1e-6 : 2.0 + 0.1 * (i % 3));
    table.lr.push_back(0.001);
    table.seconds.push_back(0.5);
  }
  LossPlotOptions options;
  options.images_per_iteration = 2;
  const std::vector<PlotPanel> panels = loss_panels(table, options);
  ASSERT_EQ(panels.size(), 5u);
  EXPECT_EQ(panels[0].title, "rpn_cls");
  EXPECT_EQ(panels[3].title, "learning rate");
  EXPECT_EQ(panels[4].title, "images/s");
  EXPECT_TRUE(panels[1].log_y);
  EXPECT_FALSE(panels[2].log_y);
  // A term: its raw values faint, their running mean bold; the speed is images per row over the row's seconds.
  ASSERT_EQ(panels[0].series.size(), 2u);
  EXPECT_TRUE(panels[0].series[0].faint);
  EXPECT_FALSE(panels[0].series[1].faint);
  EXPECT_DOUBLE_EQ(panels[4].series[0].y[10], 4.0);
  // No speed panel without the images per row.
  EXPECT_EQ(loss_panels(table).size(), 4u);
  EXPECT_THROW(loss_panels(LossTable{}), std::invalid_argument);
}

TEST(LossPlot, WritesAPngOfSmallMultiples) {
  TempDir dir;
  LossTable table;
  table.terms = {"rpn_cls", "mask", "total"};
  table.values.resize(3);
  for (int i = 1; i <= 300; ++i) {
    table.iterations.push_back(i);
    table.values[0].push_back(1.0 / i + 0.01 * (i % 7));
    table.values[1].push_back(2.0 * std::exp(-i / 100.0));
    table.values[2].push_back(table.values[0].back() + table.values[1].back());
    table.lr.push_back(0.001);
    table.seconds.push_back(1.0);
  }
  LossPlotOptions options;
  options.images_per_iteration = 1;
  plot_losses(table, dir / "loss.png", options);
  const cv::Mat image = cv::imread((dir / "loss.png").string());
  ASSERT_FALSE(image.empty());
  // Five panels on three columns: two rows of the default panel height under the title.
  EXPECT_EQ(image.cols, options.plot.width);
  EXPECT_EQ(image.rows, 2 * options.plot.panel_height + 30);
  // Something was drawn in the first panel (top left) and in the last (second row, second column); the third cell
  // of the second row stays blank.
  const int w = image.cols / 3, h = options.plot.panel_height;
  auto inked = [&](int column, int row) {
    cv::Mat gray;
    cv::cvtColor(image(cv::Rect(column * w + 10, 30 + row * h + 10, w - 20, h - 20)), gray, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(gray < 200);
  };
  EXPECT_GT(inked(0, 0), 500);
  EXPECT_GT(inked(1, 1), 500);
  EXPECT_EQ(inked(2, 1), 0);
  EXPECT_THROW(plot_losses(LossTable{}, dir / "empty.png"), std::invalid_argument);
}

TEST(LossPlot, PlotsALossLog) {
  TempDir dir;
  {
    LossLog log(dir / "loss.csv", {"total"});
    for (int i = 1; i <= 20; ++i) log.append(i, {1.0 / i}, 0.01, 0.5);
  }
  plot_loss_log(dir / "loss.csv", dir / "curve.png");
  EXPECT_FALSE(cv::imread((dir / "curve.png").string()).empty());
}

}  // namespace
}  // namespace train
}  // namespace affctx
