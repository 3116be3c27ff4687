#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "datasets/preprocess.h"
#include "datasets/umd_sample.h"

namespace affctx::datasets {
namespace {

TEST(Preprocess, MinMaxDepthOverValidPixelsAndMissingIsZero) {
  // 1x4: missing, 500, 1000, 750 mm.
  cv::Mat depth = (cv::Mat_<uint16_t>(1, 4) << 0, 500, 1000, 750);
  const cv::Mat out = normalize_depth(depth, {});
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 1), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 255.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 127.5f);
}

TEST(Preprocess, FixedDepthRangeClampsAndNanIsZero) {
  PreprocessOptions options;
  options.depth_mode = DepthMode::kFixed;
  options.fixed_min_mm = 400;
  options.fixed_max_mm = 1400;
  cv::Mat depth = (cv::Mat_<float>(1, 5) << std::numeric_limits<float>::quiet_NaN(), 300, 400, 900, 2000);
  const cv::Mat out = normalize_depth(depth, options);
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 1), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 127.5f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 4), 255.f);
  options.fixed_max_mm = 400;
  EXPECT_THROW(normalize_depth(depth, options), std::invalid_argument);
}

// A tilted table (depth grows 0.5 mm per row and falls 0.05 mm per column from 800 mm) with Kinect-like noise,
// a 60 mm block covering a fifth of the frame and a strip of missing pixels.
cv::Mat tilted_table_scene(cv::Rect block, float block_height_mm) {
  cv::Mat depth(240, 320, CV_32F);
  cv::RNG rng(7);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c)
      depth.at<float>(r, c) = 800.f + 0.5f * r - 0.05f * c + static_cast<float>(rng.gaussian(1.5));
  for (int r = block.y; r < block.y + block.height; ++r)
    for (int c = block.x; c < block.x + block.width; ++c) depth.at<float>(r, c) -= block_height_mm;
  depth(cv::Rect(0, 0, 6, depth.rows)).setTo(0);
  return depth;
}

TEST(Preprocess, TablePlaneIsFoundUnderAnObject) {
  const cv::Mat depth = tilted_table_scene({100, 60, 140, 110}, 60.f);  // 20% of the frame
  const TablePlane plane = fit_table_plane(depth);
  ASSERT_GT(plane.inliers, 0);
  EXPECT_NEAR(plane.b, 0.5, 0.01);
  EXPECT_NEAR(plane.a, -0.05, 0.01);
  EXPECT_NEAR(plane.c, 800.0, 1.0);
  // Too few valid pixels, and all of them on one row (a degenerate plane): no fit.
  cv::Mat sparse(240, 320, CV_32F, cv::Scalar(0));
  sparse(cv::Rect(0, 0, 20, 20)).setTo(900);
  EXPECT_EQ(fit_table_plane(sparse).inliers, 0);
  cv::Mat line(240, 320, CV_32F, cv::Scalar(0));
  line.row(0).setTo(900);
  EXPECT_EQ(fit_table_plane(line).inliers, 0);
  EXPECT_THROW(fit_table_plane(cv::Mat(4, 4, CV_16U, cv::Scalar(800))), std::invalid_argument);
}

TEST(Preprocess, TableModeMapsHeightAboveThePlane) {
  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  options.table_max_height_mm = 120.f;
  const cv::Mat depth = tilted_table_scene({100, 60, 140, 110}, 60.f);
  const cv::Mat out = normalize_depth(depth, options);
  // The block is 60 mm high everywhere (127.5 of 255), though the table under it spans 55 mm of depth; the table
  // is 0 up to its noise; the missing strip is 0.
  EXPECT_NEAR(cv::mean(out(cv::Rect(110, 70, 120, 90)))[0], 127.5, 1.5);
  EXPECT_NEAR(out.at<float>(65, 105), 127.5f, 8.f);
  EXPECT_NEAR(out.at<float>(165, 235), 127.5f, 8.f);
  EXPECT_LT(cv::mean(out(cv::Rect(10, 180, 300, 50)))[0], 2.0);
  EXPECT_EQ(cv::countNonZero(out(cv::Rect(0, 0, 6, 240))), 0);
  // Taller than the range clamps to 255; nothing valid at all is all 0.
  EXPECT_FLOAT_EQ(normalize_depth(tilted_table_scene({100, 60, 140, 110}, 200.f), options).at<float>(100, 150),
                  255.f);
  bool found = false;
  normalize_depth(depth, options, &found);
  EXPECT_TRUE(found);
  EXPECT_EQ(cv::countNonZero(normalize_depth(cv::Mat(240, 320, CV_16U, cv::Scalar(0)), options, &found)), 0);
  EXPECT_FALSE(found);  // the dataset warns, naming the file
  found = false;
  normalize_depth(depth, PreprocessOptions{}, &found);
  EXPECT_TRUE(found);  // min-max has no plane to miss
  options.table_max_height_mm = 0.f;
  EXPECT_THROW(normalize_depth(depth, options), std::invalid_argument);
  EXPECT_EQ(parse_depth_mode("table"), DepthMode::kTable);
  EXPECT_EQ(depth_mode_name(DepthMode::kTable), "table");
  EXPECT_THROW(parse_depth_mode("height"), std::invalid_argument);
}

TEST(Preprocess, BlueIsReplacedByDepthAndMeansAreSubtracted) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {10, 20, 30};
  bgr.at<cv::Vec3b>(0, 1) = {200, 100, 250};
  cv::Mat depth = (cv::Mat_<uint16_t>(1, 2) << 600, 800);
  const cv::Mat input = make_rgbd_input(bgr, depth, {});
  const cv::Vec3f a = input.at<cv::Vec3f>(0, 0), b = input.at<cv::Vec3f>(0, 1);
  EXPECT_FLOAT_EQ(a[0], 0.f - 144.f);  // nearest -> 0, blue (10) discarded
  EXPECT_FLOAT_EQ(a[1], 20.f - 115.95f);
  EXPECT_FLOAT_EQ(a[2], 30.f - 122.77f);
  EXPECT_FLOAT_EQ(b[0], 255.f - 144.f);
  EXPECT_FLOAT_EQ(b[1], 100.f - 115.95f);
  EXPECT_FLOAT_EQ(b[2], 250.f - 122.77f);
  const Tensor t = image_to_tensor(input);
  ASSERT_EQ(t.shape(), (Shape{3, 1, 2}));
  EXPECT_FLOAT_EQ(t[0 * 2 + 1], b[0]);
  EXPECT_FLOAT_EQ(t[1 * 2 + 0], a[1]);
  EXPECT_FLOAT_EQ(t[2 * 2 + 1], b[2]);
  EXPECT_EQ(cv::norm(tensor_to_image(t), input, cv::NORM_INF), 0.0);
}

TEST(Preprocess, ResizeToShorterSideWithLongerSideCapped) {
  PreprocessOptions options;  // 600 / 1000
  EXPECT_FLOAT_EQ(resize_scale(640, 480, options), 1.25f);
  EXPECT_EQ(scaled_size(640, 480, 1.25f), cv::Size(800, 600));
  options.max_side = 700;  // 800 would exceed it
  const float capped = resize_scale(640, 480, options);
  EXPECT_FLOAT_EQ(capped, 700.f / 640.f);
  EXPECT_EQ(scaled_size(640, 480, capped), cv::Size(700, 525));
  options.shorter_side = 120;
  options.max_side = 1000;
  EXPECT_EQ(scaled_size(640, 480, resize_scale(640, 480, options)), cv::Size(160, 120));
}

TEST(Preprocess, LabelsResizeByNearestNeighbour) {
  cv::Mat label = (cv::Mat_<uint8_t>(2, 2) << 1, 2, 3, 7);
  const cv::Mat up = resize_labels(label, {4, 4});
  const cv::Mat expected = (cv::Mat_<uint8_t>(4, 4) << 1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 7, 7, 3, 3, 7, 7);
  EXPECT_EQ(cv::countNonZero(up != expected), 0);
  cv::Mat big(8, 8, CV_8U, cv::Scalar(0));
  big(cv::Rect(4, 0, 4, 8)).setTo(5);
  const cv::Mat down = resize_labels(big, {2, 2});
  // Only values that were in the map: no blending.
  EXPECT_EQ(down.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(down.at<uint8_t>(1, 1), 5);
}

TEST(Preprocess, TightBoxScaleAndFlip) {
  cv::Mat label(10, 20, CV_8U, cv::Scalar(0));
  label(cv::Rect(3, 2, 5, 4)).setTo(4);  // columns 3..7, rows 2..5
  label.at<uint8_t>(7, 9) = 1;
  const Box box = tight_box(label);
  EXPECT_EQ(box, (Box{3, 2, 10, 8}));
  EXPECT_EQ(scale_box(box, 0.5f), (Box{1.5f, 1, 5, 4}));
  EXPECT_EQ(flip_box(box, 20), (Box{10, 2, 17, 8}));
  EXPECT_EQ(flip_box(flip_box(box, 20), 20), box);
  EXPECT_EQ(tight_box(cv::Mat(3, 3, CV_8U, cv::Scalar(0))), (Box{0, 0, 0, 0}));
  const std::array<float, 7> present = {1, 0, 0, 1, 0, 0, 0};
  EXPECT_EQ(attributes_present(label), present);
}

TEST(Preprocess, FlipMirrorsImageMapsAndBoxTogether) {
  UmdSample sample;
  const int h = 3, w = 4;
  sample.image = Tensor(Shape{3, h, w});
  for (int64_t i = 0; i < sample.image.numel(); ++i) sample.image[i] = static_cast<float>(i);
  sample.label = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  sample.label(cv::Rect(0, 1, 2, 1)).setTo(2);  // columns 0..1 of row 1
  for (int k = 0; k < 7; ++k) sample.ranks.push_back(sample.label == 2);
  sample.box = tight_box(sample.label);
  const UmdSample flipped = flip_sample(sample);
  EXPECT_TRUE(flipped.flipped);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        EXPECT_EQ(flipped.image[(c * h + y) * w + x], sample.image[(c * h + y) * w + (w - 1 - x)]);
  EXPECT_EQ(flipped.label.at<uint8_t>(1, 3), 2);
  EXPECT_EQ(flipped.label.at<uint8_t>(1, 0), 0);
  EXPECT_EQ(sample.label.at<uint8_t>(1, 0), 2) << "the original must not change";
  EXPECT_EQ(flipped.ranks[6].at<uint8_t>(1, 2), 255);
  // The flipped box is the tight box of the flipped label.
  EXPECT_EQ(flipped.box, tight_box(flipped.label));
  EXPECT_EQ(flip_sample(flipped).box, sample.box);
}

TEST(Preprocess, ZoomScalesImageMapsAndBoxAboutTheBoxCentre) {
  // A 40x30 sample whose object (label 4, box [10, 8, 30, 20)) is a bright rectangle on a zero background.
  UmdSample sample;
  const int h = 30, w = 40;
  sample.image = Tensor(Shape{3, h, w});
  sample.label = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  sample.label(cv::Rect(10, 8, 20, 12)).setTo(4);
  sample.label(cv::Rect(10, 8, 2, 12)).setTo(1);  // a thin grasp part at the left edge of the object
  for (int k = 0; k < 7; ++k) sample.ranks.push_back(sample.label == k + 1);
  for (int c = 0; c < 3; ++c)
    for (int y = 8; y < 20; ++y)
      for (int x = 10; x < 30; ++x) sample.image[(c * h + y) * w + x] = 50.f;
  sample.box = tight_box(sample.label);
  sample.attributes = attributes_present(sample.label);
  sample.scale = 0.5f;

  const UmdSample out = zoom_sample(sample, 0.5f);  // about the centre (20, 14)
  EXPECT_EQ(out.box, (Box{15, 11, 25, 17}));
  EXPECT_EQ(out.box, tight_box(out.label)) << "the mapped box is the tight box of the zoomed label";
  EXPECT_FLOAT_EQ(out.scale, 0.25f);
  EXPECT_EQ(out.label.at<uint8_t>(14, 20), 4);
  EXPECT_EQ(out.label.at<uint8_t>(14, 15), 1);
  EXPECT_EQ(out.label.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(out.ranks[3].at<uint8_t>(14, 20), 255);
  EXPECT_NEAR(out.image[(1 * h + 14) * w + 20], 50.f, 1e-3);
  EXPECT_FLOAT_EQ(out.image[(1 * h + 5) * w + 5], 0.f) << "outside the object stays background";
  EXPECT_EQ(sample.label.at<uint8_t>(8, 10), 1) << "the original must not change";

  // Zooming in 3x crops: the box is clipped to the image and the grasp part, pushed out, leaves the attributes.
  const UmdSample in = zoom_sample(sample, 3.f);
  EXPECT_EQ(in.box, (Box{0, 0, 40, 30}));
  EXPECT_EQ(in.attributes[0], 0.f);
  EXPECT_EQ(in.attributes[3], 1.f);
  EXPECT_NEAR(in.image[(2 * h + 15) * w + 20], 50.f, 1e-3);

  EXPECT_EQ(zoom_sample(sample, 1.f).box, sample.box);
  EXPECT_THROW(zoom_sample(sample, 0.f), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::datasets
