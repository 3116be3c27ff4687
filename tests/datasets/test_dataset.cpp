// Synthesize -> load round trip, flips through the dataset, the prefetching iterator and the HDF5 cache.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/cache.h"
#include "datasets/prefetch.h"
#include "synth/synth.h"
#include "datasets/umd_dataset.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;

constexpr int kWidth = 64, kHeight = 48;

class DatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    synth_.out = dir_->path();
    synth_.tools_per_category = 1;
    synth_.frames_per_tool = 2;
    synth_.seed = 11;
    synth_.width = kWidth;
    synth_.height = kHeight;
    synthesize_dataset(synth_);
  }
  static void TearDownTestSuite() { delete dir_; }
  static DatasetOptions options(Side side = Side::kTrain) {
    DatasetOptions o;
    o.root = dir_->path();
    o.side = side;
    o.expected_width = kWidth;
    o.expected_height = kHeight;
    o.preprocess.shorter_side = kHeight;  // no resize: samples compare pixel for pixel with what was written
    return o;
  }
  static TempDir* dir_;
  static SynthOptions synth_;
};
TempDir* DatasetTest::dir_ = nullptr;
SynthOptions DatasetTest::synth_;

TEST_F(DatasetTest, RoundTripReturnsWhatTheGeneratorWrote) {
  for (Side side : {Side::kTrain, Side::kTest}) {
    const UmdDataset dataset(options(side));
    ASSERT_EQ(dataset.size(), (side == Side::kTrain ? 8u : 9u) * 2);
    for (size_t i = 0; i < dataset.size(); ++i) {
      const FrameRecord& record = dataset.frame(i);
      const RawFrame written = synth_frame(synth_, record.category, 1, record.frame);
      const UmdSample sample = dataset.get(i);
      EXPECT_EQ(sample.id, record.id);
      ASSERT_EQ(sample.label.size(), cv::Size(kWidth, kHeight));
      EXPECT_EQ(cv::countNonZero(sample.label != written.label), 0) << record.id;
      ASSERT_EQ(sample.ranks.size(), 7u);
      for (int k = 0; k < 7; ++k) EXPECT_EQ(cv::countNonZero(sample.ranks[k] != written.ranks[k]), 0) << k;
      EXPECT_EQ(sample.box, tight_box(written.label)) << record.id;
      EXPECT_EQ(sample.attributes, attributes_present(written.label));
      EXPECT_FLOAT_EQ(sample.scale, 1.f);

      // Depth is lossless (16-bit PNG): the raw frame holds the written millimetres, and the input's depth
      // channel is exactly their normalisation.
      const RawFrame read = read_raw_frame(frame_paths(dataset.root(), record.tool, record.frame), kWidth, kHeight);
      EXPECT_EQ(cv::countNonZero(read.depth != written.depth), 0) << record.id;
      const cv::Mat depth_channel = normalize_depth(written.depth, {});
      const cv::Mat input = tensor_to_image(sample.image);
      double worst = 0;
      for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x)
          worst = std::max<double>(worst, std::abs(input.at<cv::Vec3f>(y, x)[0] + kDepthMean - depth_channel.at<float>(y, x)));
      EXPECT_LT(worst, 1e-3) << record.id;
    }
  }
}

TEST_F(DatasetTest, ResizedSamplesKeepBoxesAndMapsTogether) {
  DatasetOptions o = options();
  o.preprocess.shorter_side = 96;  // x2
  const UmdDataset dataset(o);
  const UmdSample sample = dataset.get(0);
  EXPECT_EQ(sample.image.shape(), (Shape{3, 96, 128}));
  EXPECT_FLOAT_EQ(sample.scale, 2.f);
  EXPECT_EQ(sample.box, tight_box(sample.label)) << "an exact x2 nearest-neighbour resize keeps the tight box";
  const FullResolutionLabels full = dataset.full_resolution_labels(0);
  EXPECT_EQ(full.label.size(), cv::Size(kWidth, kHeight));
  EXPECT_EQ(scale_box(full.box, 2.f), sample.box);
}

TEST_F(DatasetTest, FlippedSampleIsTheMirrorOfThePlainOne) {
  const UmdDataset dataset(options());
  const UmdSample plain = dataset.get(3), flipped = dataset.get(3, true);
  EXPECT_TRUE(flipped.flipped);
  cv::Mat mirrored;
  cv::flip(plain.label, mirrored, 1);
  EXPECT_EQ(cv::countNonZero(flipped.label != mirrored), 0);
  EXPECT_EQ(flipped.box, flip_box(plain.box, kWidth));
  EXPECT_EQ(flipped.box, tight_box(flipped.label));
  const cv::Mat a = tensor_to_image(plain.image), b = tensor_to_image(flipped.image);
  cv::flip(a, mirrored, 1);
  EXPECT_EQ(cv::norm(mirrored, b, cv::NORM_INF), 0.0);
  const FullResolutionLabels full = dataset.full_resolution_labels(3, true);
  EXPECT_EQ(cv::countNonZero(full.label != flipped.label), 0);
}

TEST_F(DatasetTest, EpochOrderIsSeededAndDoubledByFlips) {
  DatasetOptions o = options();
  o.flip = true;
  const UmdDataset dataset(o);
  Rng a(5), b(5), c(6);
  const auto order = epoch_order(dataset, &a);
  ASSERT_EQ(order.size(), 2 * dataset.size());
  std::set<std::pair<size_t, bool>> seen;
  for (const auto& ref : order) seen.insert({ref.index, ref.flip});
  EXPECT_EQ(seen.size(), order.size()) << "every frame once plain and once flipped";
  const auto same = epoch_order(dataset, &b), other = epoch_order(dataset, &c);
  EXPECT_TRUE(std::equal(order.begin(), order.end(), same.begin(),
                         [](auto x, auto y) { return x.index == y.index && x.flip == y.flip; }));
  EXPECT_FALSE(std::equal(order.begin(), order.end(), other.begin(),
                          [](auto x, auto y) { return x.index == y.index && x.flip == y.flip; }));
}

TEST_F(DatasetTest, PrefetcherYieldsTheOrderAndResumesMidEpoch) {
  const UmdDataset dataset(options());
  Rng rng(3);
  const auto order = epoch_order(dataset, &rng);
  Prefetcher prefetch(dataset, order, 2);
  size_t n = 0;
  while (auto sample = prefetch.next()) {
    ASSERT_LT(n, order.size());
    EXPECT_EQ(sample->id, dataset.frame(order[n].index).id);
    EXPECT_EQ(sample->flipped, order[n].flip);
    ++n;
  }
  EXPECT_EQ(n, order.size());
  EXPECT_FALSE(prefetch.next().has_value());

  Prefetcher resumed(dataset, order, 2, 5);
  EXPECT_EQ(resumed.next()->id, dataset.frame(order[5].index).id);
  // Destroying a Prefetcher with samples still queued stops its thread cleanly.
}

// The nice values of this process's threads, from /proc/self/task/<tid>/stat (field 19).
std::vector<int> thread_nice_values() {
  std::vector<int> values;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (stat.rfind(')') == std::string::npos) continue;  // a thread that ended while we looked
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (name) "
    std::string field;
    for (int i = 3; i <= 19 && fields >> field; ++i)
      if (i == 19) values.push_back(std::stoi(field));
  }
  return values;
}

TEST_F(DatasetTest, PrefetcherWithANiceValueLowersOnlyItsThreadAndStillYieldsTheOrder) {
  const UmdDataset dataset(options());
  Rng rng(5);
  const auto order = epoch_order(dataset, &rng);
  const auto niced = [] {
    const std::vector<int> v = thread_nice_values();
    return std::count(v.begin(), v.end(), 19);
  };
  const auto before = niced();  // other threads of the test runner, if it runs niced itself
  const int caller = ::getpriority(PRIO_PROCESS, 0);
  Prefetcher prefetch(dataset, order, 2, 0, 19);
  size_t n = 0;
  while (auto sample = prefetch.next()) {
    if (n == 0) EXPECT_EQ(niced(), before + 1) << "the decoding thread, and only it, runs at nice 19";
    ASSERT_LT(n, order.size());
    EXPECT_EQ(sample->id, dataset.frame(order[n].index).id);
    EXPECT_EQ(sample->flipped, order[n].flip);
    ++n;
  }
  EXPECT_EQ(n, order.size());
  EXPECT_EQ(::getpriority(PRIO_PROCESS, 0), caller) << "the calling thread keeps its priority";
}

TEST_F(DatasetTest, CacheReturnsIdenticalSamplesAndNoticesChangedSettings) {
  TempDir cache_dir;
  DatasetOptions o = options();
  o.cache_dir = cache_dir.path();
  o.preprocess.shorter_side = 24;
  std::string cache_file;
  {
    const UmdDataset first(o);
    const UmdSample fresh = first.get(1);
    const UmdSample cached = first.get(1);  // now from the cache
    EXPECT_EQ(cv::norm(tensor_to_image(fresh.image), tensor_to_image(cached.image), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::countNonZero(fresh.label != cached.label), 0);
    for (int k = 0; k < 7; ++k) EXPECT_EQ(cv::countNonZero(fresh.ranks[k] != cached.ranks[k]), 0);
    EXPECT_EQ(fresh.box, cached.box);
    EXPECT_EQ(fresh.attributes, cached.attributes);
    EXPECT_EQ(fresh.category, cached.category);
    EXPECT_EQ(fresh.category_index, cached.category_index);
    EXPECT_EQ(fresh.scale, cached.scale);
    const UmdSample flipped = first.get(1, true);
    EXPECT_EQ(flipped.box, flip_box(fresh.box, fresh.width()));
  }
  const auto cache_files = [&] {
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(cache_dir.path()))
      if (entry.path().extension() == ".h5") files.push_back(entry.path().string());
    return files;
  };
  ASSERT_EQ(cache_files().size(), 1u);
  cache_file = cache_files()[0];
  {
    const UmdDataset again(o);  // reopens the same file
    EXPECT_EQ(again.get(1).image.shape(), (Shape{3, 24, 32}));
  }
  o.preprocess.shorter_side = 12;  // another setting, another file
  const UmdDataset other(o);
  EXPECT_EQ(other.get(1).image.shape(), (Shape{3, 12, 16}));
  EXPECT_EQ(cache_files().size(), 2u);

  // A corrupt cache file is replaced, not trusted.
  o.preprocess.shorter_side = 24;
  std::ofstream(cache_file, std::ios::trunc) << "garbage";
  const UmdDataset rebuilt(o);
  EXPECT_EQ(rebuilt.get(1).image.shape(), (Shape{3, 24, 32}));
}

TEST_F(DatasetTest, TableModeCachesPerFitVersionAndIntrinsics) {
  DatasetOptions table = options();
  table.preprocess.depth_mode = DepthMode::kTable;
  table.preprocess.intrinsics = {52.5, 52.5, 31.5, 23.5};  // the Kinect's at 640x480, scaled to 64x48
  const std::string key = UmdDataset(table).cache_key();
  EXPECT_NE(key.find("support_plane_v1"), std::string::npos) << key;
  EXPECT_NE(key.find("intrinsics=52.5,52.5,31.5,23.5"), std::string::npos) << key;
  DatasetOptions other = table;
  other.preprocess.intrinsics.fx = 60;
  EXPECT_NE(UmdDataset(other).cache_key(), key);
  DatasetOptions minmax = options();  // the intrinsics do not matter there
  const std::string minmax_key = UmdDataset(minmax).cache_key();
  minmax.preprocess.intrinsics.fx = 60;
  EXPECT_EQ(UmdDataset(minmax).cache_key(), minmax_key);

  // The synthetic frame's support is found (the depth channel is not all 0) and the tool stands above it.
  const UmdDataset dataset(table);
  const UmdSample sample = dataset.get(0);
  const int h = sample.label.rows, w = sample.label.cols;
  double object = 0, background = 0;
  int objects = 0, backgrounds = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float depth = sample.image[static_cast<int64_t>(y) * w + x] + kDepthMean;  // channel 0
      if (sample.label.at<uint8_t>(y, x) != 0) {
        object += depth;
        ++objects;
      } else {
        background += depth;
        ++backgrounds;
      }
    }
  ASSERT_GT(objects, 0);
  ASSERT_GT(backgrounds, 0);
  EXPECT_GT(object / objects, background / backgrounds + 5.0);
}

}  // namespace
}  // namespace affctx::datasets
