// Zoomed training samples (data.object_zoom) and the window they share with eval's zoomed second pass.
#include <gtest/gtest.h>

#include "datasets/prefetch.h"
#include "synth/synth.h"
#include "datasets/umd_dataset.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;

TEST(ZoomWindow, KeepsTheFramesAspectCentresOnTheBoxAndStaysInside) {
  const cv::Rect whole = zoom_window({100, 100, 140, 130}, 640, 480, 1.f);
  EXPECT_EQ(whole, cv::Rect(0, 0, 640, 480)) << "zoom 1: the whole frame";
  const cv::Rect w = zoom_window({300, 220, 340, 260}, 640, 480, 2.f);
  EXPECT_EQ(w.size(), cv::Size(320, 240));
  EXPECT_NEAR(w.x + w.width / 2.0, 320, 1);
  EXPECT_NEAR(w.y + w.height / 2.0, 240, 1);
  const cv::Rect corner = zoom_window({0, 0, 30, 20}, 640, 480, 4.f);
  EXPECT_EQ(corner, cv::Rect(0, 0, 160, 120)) << "shifted to lie inside the frame";
  // A box larger than the zoomed window widens it: the box and a margin stay inside.
  const cv::Rect big = zoom_window({100, 200, 500, 260}, 640, 480, 3.f);
  EXPECT_LE(big.x, 100 - 40);
  EXPECT_GE(big.x + big.width, 500 + 40);
  EXPECT_NEAR(static_cast<double>(big.height) / big.width, 0.75, 0.01);
  const cv::Rect huge = zoom_window({0, 0, 640, 480}, 640, 480, 2.f);
  EXPECT_EQ(huge, cv::Rect(0, 0, 640, 480));
}

TEST(ObjectZoom, EpochsHoldEachFrameZoomedTooAndTheBoxFillsMoreOfIt) {
  TempDir dir;
  SynthOptions synth;
  synth.out = dir.path();
  synth.tools_per_category = 1;
  synth.frames_per_tool = 1;
  synth.width = 160;
  synth.height = 120;
  synth.contact_sheet = false;
  synthesize_dataset(synth);
  DatasetOptions options;
  options.root = dir.path();
  options.expected_width = 160;
  options.expected_height = 120;
  options.preprocess.shorter_side = 60;
  options.preprocess.max_side = 80;
  options.flip = true;
  const UmdDataset plain(options);
  options.object_zoom = 2.f;
  options.cache_dir = dir / "cache";
  const UmdDataset zoomed(options);
  EXPECT_EQ(epoch_order(plain, nullptr).size(), plain.size() * 2);
  EXPECT_EQ(epoch_order(zoomed, nullptr).size(), zoomed.size() * 4) << "plain, flipped, zoomed, zoomed and flipped";
  EXPECT_THROW(plain.get(0, false, true), std::invalid_argument) << "no zoom configured";
  for (size_t i = 0; i < zoomed.size(); ++i) {
    const UmdSample whole = zoomed.get(i), close = zoomed.get(i, false, true);
    const UmdSample cached = zoomed.get(i, false, true);
    EXPECT_NE(close.id, whole.id) << "stored apart in the cache";
    EXPECT_EQ(cv::countNonZero(cached.label != close.label), 0) << "read back from the cache unchanged";
    ASSERT_EQ(close.image.size(1), whole.image.size(1));
    ASSERT_EQ(close.image.size(2), whole.image.size(2));
    const float whole_w = whole.box[2] - whole.box[0], close_w = close.box[2] - close.box[0];
    EXPECT_GT(close_w, whole_w * 1.3f) << close.id << ": the object is larger in the zoomed sample";
    EXPECT_EQ(close.attributes, whole.attributes) << close.id << ": the window holds the whole object";
    EXPECT_GT(close.scale, whole.scale * 1.3f);
  }
}

}  // namespace
}  // namespace affctx::datasets
