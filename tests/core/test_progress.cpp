// Progress output: the plain log every N iterations and the redrawn terminal bar.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/progress.h"

namespace affctx {
namespace train {
namespace {

int count(const std::string& text, const std::string& part) {
  int n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(Progress, PlainStylePrintsOneLineEveryNIterations) {
  std::ostringstream out;
  ProgressOptions options;
  options.total_iterations = 25;
  options.iterations_per_epoch = 10;
  options.images_per_iteration = 2;
  options.log_every = 10;
  options.window = 5;
  options.style = ProgressStyle::Plain;
  Progress progress(out, options);
  EXPECT_FALSE(progress.uses_bar());
  for (int i = 1; i <= 25; ++i) progress.update(i, {{"mask", double(i)}, {"total", 2.0 * i}}, 0.001, 0.5);
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\n"), 3) << text;  // iterations 10, 20 and the last one
  EXPECT_EQ(count(text, "\r"), 0);
  EXPECT_NE(text.find("epoch 1/3 it 10/25"), std::string::npos) << text;
  EXPECT_NE(text.find("epoch 3/3 it 25/25"), std::string::npos) << text;
  EXPECT_NE(text.find("4 img/s"), std::string::npos) << text;  // 2 images per 0.5 s
  // Running mean over the last 5 iterations at 10: (6+7+8+9+10)/5 = 8.
  EXPECT_NE(text.find("it 10/25 4 img/s ETA 00:08 lr 0.001 mask 8 total 16"), std::string::npos) << text;
  EXPECT_DOUBLE_EQ(progress.running_mean("mask"), 23.0);
  EXPECT_TRUE(std::isnan(progress.running_mean("nope")));
  // Evaluation has no learning rate: a NaN one is left out of the line.
  std::ostringstream eval_out;
  options.iterations_per_epoch = 0;
  Progress eval_progress(eval_out, options);
  for (int i = 1; i <= 10; ++i) eval_progress.update(i, {}, std::nan(""), 0.5);
  EXPECT_NE(eval_out.str().find("it 10/25 4 img/s ETA 00:08\n"), std::string::npos) << eval_out.str();
  EXPECT_EQ(eval_out.str().find("lr"), std::string::npos) << eval_out.str();
}

TEST(Progress, BarStyleRedrawsOneLine) {
  std::ostringstream out;
  ProgressOptions options;
  options.total_iterations = 4;
  options.style = ProgressStyle::Bar;
  Progress progress(out, options);
  EXPECT_TRUE(progress.uses_bar());
  progress.update(1, {{"total", 1.0}}, 0.01, 1.0);
  progress.update(2, {{"total", 3.0}}, 0.01, 1.0);
  progress.message("checkpoint saved");
  progress.update(3, {{"total", 2.0}}, 0.01, 1.0);
  progress.finish();
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\r["), 3) << text;
  EXPECT_NE(text.find("[##########..........] it 2/4"), std::string::npos) << text;
  EXPECT_NE(text.find("total 2"), std::string::npos) << text;  // mean of 1 and 3
  EXPECT_NE(text.find("\r\x1b[Kcheckpoint saved\n"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

TEST(Progress, AutoStyleOnAStringStreamIsPlain) {
  std::ostringstream out;
  EXPECT_FALSE(Progress(out, ProgressOptions{}).uses_bar());
}

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(format_duration(65), "01:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(std::nan("")), "--:--");
}

}  // namespace
}  // namespace train
}  // namespace affctx
