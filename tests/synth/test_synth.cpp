#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include <omp.h>
#include <opencv2/imgcodecs.hpp>

#include "synth/synth.h"
#include "synth/synth_3d.h"
#include "datasets/umd_dataset.h"
#include "tests/datasets/temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

// Every file under `root`, relative path -> contents.
std::map<std::string, std::string> read_tree(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    files[fs::relative(entry.path(), root).string()] =
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return files;
}

SynthOptions tiny(const std::string& out, uint64_t seed) {
  SynthOptions options;
  options.out = out;
  options.tools_per_category = 1;
  options.frames_per_tool = 2;
  options.width = 48;
  options.height = 36;
  options.seed = seed;
  return options;
}

TEST(Synth, WritesTheUmdLayout) {
  TempDir dir;
  const SynthReport report = synthesize_dataset(tiny(dir.path(), 1));
  EXPECT_EQ(report.tools, 17);
  EXPECT_EQ(report.frames, 34);
  for (const char* name : {kInstanceSplitFile, kNovelSplitFile, kCategoriesFile, "contact_sheet.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  const FramePaths paths = frame_paths(dir.path(), "shovel_01", 2);
  for (const auto* file : {&paths.rgb, &paths.depth, &paths.label, &paths.label_rank})
    EXPECT_TRUE(fs::is_regular_file(*file)) << *file;
  std::ifstream categories(dir / kCategoriesFile);
  std::vector<std::string> names(std::istream_iterator<std::string>(categories), {});
  ASSERT_EQ(names.size(), 17u);
  EXPECT_EQ(names[0], "bowl");
  EXPECT_FALSE(cv::imread(report.contact_sheet).empty());
  EXPECT_THROW(synthesize_dataset(tiny(dir.path(), 1)), std::runtime_error) << "refuses to overwrite";
  SynthOptions forced = tiny(dir.path(), 1);
  forced.force = true;
  EXPECT_NO_THROW(synthesize_dataset(forced));
}

TEST(Synth, ByteIdenticalForASeedWhateverTheThreadCount) {
  TempDir a, b, c;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  synthesize_dataset(tiny(a.path(), 42));
  omp_set_num_threads(std::max(2, threads));
  synthesize_dataset(tiny(b.path(), 42));
  synthesize_dataset(tiny(c.path(), 43));
  omp_set_num_threads(threads);
  const auto tree_a = read_tree(a.path()), tree_b = read_tree(b.path()), tree_c = read_tree(c.path());
  const auto frame_files = std::count_if(tree_a.begin(), tree_a.end(),
                                         [](const auto& file) { return file.first.rfind("tools/", 0) == 0; });
  ASSERT_EQ(frame_files, 17 * 2 * 5) << "four UMD files and the scene JSON per frame";
  EXPECT_TRUE(tree_a == tree_b) << "same seed, different thread count: the bytes differ";
  EXPECT_NE(tree_a.at("tools/mug_01/mug_01_00000001_rgb.jpg"), tree_c.at("tools/mug_01/mug_01_00000001_rgb.jpg"));
}

TEST(Synth, FlatStyleIsStillReachable) {
  TempDir a, b;
  SynthOptions flat = tiny(a.path(), 42), three_d = tiny(b.path(), 42);
  flat.style = SynthStyle::kFlat;
  synthesize_dataset(flat);
  synthesize_dataset(three_d);
  const FramePaths fa = frame_paths(a.path(), "mug_01", 1), fb = frame_paths(b.path(), "mug_01", 1);
  EXPECT_FALSE(fs::exists(scene_json_path(fa))) << "the flat style has no scene ground truth";
  EXPECT_TRUE(fs::is_regular_file(scene_json_path(fb)));
  const RawFrame raw = read_raw_frame(fa, 48, 36);
  EXPECT_EQ(cv::countNonZero(raw.label != synth_frame(flat, "mug", 1, 1).label), 0);
  EXPECT_EQ(parse_synth_style("flat"), SynthStyle::kFlat);
  EXPECT_EQ(parse_synth_style("3d"), SynthStyle::k3d);
  EXPECT_THROW(parse_synth_style("2.5d"), std::invalid_argument);
}

// The flat style: at a moderate size, every category's frames carry exactly its affordances, ranks agree with labels, and the
// object stands out of the table in depth.
TEST(Synth, FramesAreConsistentAndLearnable) {
  const int width = 160, height = 120;
  for (const auto& category : umd_categories()) {
    for (int instance = 1; instance <= 2; ++instance) {
      const std::string tool_name = ToolName{category.name, instance}.str();
      const Tool tool = synth_tool(category.name, instance, 3);
      std::array<bool, 8> seen{};
      for (int frame = 1; frame <= 4; ++frame) {
        const RawFrame raw = render_frame(tool, tool_name, frame, 4, 3, width, height);
        ASSERT_EQ(raw.bgr.size(), cv::Size(width, height));
        ASSERT_EQ(raw.depth.type(), CV_16U);
        // Fit the table plane d = p0 + p1 x + p2 y to the valid background pixels; the object must stand above it.
        int object = 0, missing = 0;
        cv::Mat A(0, 3, CV_64F), b(0, 1, CV_64F);
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            const int label = raw.label.at<uint8_t>(y, x);
            seen[label] = true;
            for (int k = 1; k <= 7; ++k)
              ASSERT_EQ(raw.ranks[k - 1].at<uint8_t>(y, x) == 1, label == k) << tool_name << " " << x << "," << y;
            const int d = raw.depth.at<uint16_t>(y, x);
            if (d == 0) {
              ++missing;
            } else if (label) {
              ++object;
            } else {
              A.push_back(cv::Mat(cv::Matx13d(1, x, y)));
              b.push_back(static_cast<double>(d));
            }
          }
        }
        cv::Mat plane;
        ASSERT_TRUE(cv::solve(A, b, plane, cv::DECOMP_SVD));
        double height_sum = 0;
        for (int y = 0; y < height; ++y)
          for (int x = 0; x < width; ++x) {
            const int d = raw.depth.at<uint16_t>(y, x);
            if (d && raw.label.at<uint8_t>(y, x))
              height_sum += plane.at<double>(0) + plane.at<double>(1) * x + plane.at<double>(2) * y - d;
          }
        EXPECT_GT(object, 200) << tool_name << " frame " << frame << ": the object is too small";
        EXPECT_GT(missing, 0) << "Kinect-like holes";
        EXPECT_LT(missing, width * height / 10);
        EXPECT_GT(height_sum / std::max(1, object), 2.0) << tool_name << ": mean height above the table (mm)";
        // The object stays in view as it turns.
        const Box box = tight_box(raw.label);
        EXPECT_GT(box[0], 0);
        EXPECT_GT(box[1], 0);
        EXPECT_LT(box[2], width);
        EXPECT_LT(box[3], height);
      }
      for (int k = 1; k <= 7; ++k) {
        const bool expected = std::count(category.affordances.begin(), category.affordances.end(), k) > 0;
        EXPECT_EQ(seen[k], expected) << tool_name << ": affordance " << affordance_names()[k];
      }
    }
  }
}

TEST(Synth, SecondaryRanksArePlausible) {
  const Tool mug = synth_tool("mug", 1, 5);
  const RawFrame raw = render_frame(mug, "mug_01", 1, 4, 5, 160, 120);
  // On the wall: wrap-grasp is the top rank and grasp the second.
  const cv::Mat wall = raw.label == kWrapGrasp;
  ASSERT_GT(cv::countNonZero(wall), 0);
  double lo, hi;
  cv::minMaxLoc(raw.ranks[kGrasp - 1], &lo, &hi, nullptr, nullptr, wall);
  EXPECT_EQ(lo, 2);
  EXPECT_EQ(hi, 2);
  const Tool turner = synth_tool("turner", 1, 5);
  const RawFrame t = render_frame(turner, "turner_01", 1, 4, 5, 160, 120);
  const cv::Mat plate = t.label == kSupport;
  ASSERT_GT(cv::countNonZero(plate), 0);
  cv::minMaxLoc(t.ranks[kScoop - 1], &lo, &hi, nullptr, nullptr, plate);
  EXPECT_EQ(lo, 2);
}

TEST(Synth, V73FilesLoadLikeV5) {
  TempDir dir;
  SynthOptions options = tiny(dir.path(), 9);
  options.tools_per_category = 1;
  options.frames_per_tool = 1;
  options.mat_version = MatVersion::kV73;
  synthesize_dataset(options);
  DatasetOptions o;
  o.root = dir.path();
  o.expected_width = 48;
  o.expected_height = 36;
  o.preprocess.shorter_side = 36;
  const UmdDataset dataset(o);
  const UmdSample sample = dataset.get(0);
  const RawFrame written = synth_frame(options, "bowl", 1, 1);
  EXPECT_EQ(cv::countNonZero(sample.label != written.label), 0);
}

}  // namespace
}  // namespace affctx::datasets
