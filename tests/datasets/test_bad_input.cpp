// Every kind of bad frame is an error naming the file, or with skip_bad a warning, a skipped frame and a count.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <matio.h>
#include <opencv2/imgcodecs.hpp>

#include "datasets/image_file.h"
#include "datasets/prefetch.h"
#include "datasets/stats.h"
#include "synth/synth.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

constexpr int kWidth = 32, kHeight = 24;

// A one-tool-per-category dataset (2 frames each) in a fresh folder, and the paths of bowl_01's first frame.
struct BadFixture {
  TempDir dir;
  FramePaths bowl;
  BadFixture() {
    SynthOptions options;
    options.out = dir.path();
    options.tools_per_category = 1;
    options.frames_per_tool = 2;
    options.width = kWidth;
    options.height = kHeight;
    options.contact_sheet = false;
    synthesize_dataset(options);
    bowl = frame_paths(dir.path(), "bowl_01", 1);
  }
  DatasetOptions options(bool skip_bad = false) const {
    DatasetOptions o;
    o.root = dir.path();
    o.expected_width = kWidth;
    o.expected_height = kHeight;
    o.preprocess.shorter_side = kHeight;
    o.skip_bad = skip_bad;
    return o;  // train side: bowl_01 is its first tool, so frame 0 is bowl_01_00000001
  }
  // get(0) must fail with a message naming `file` and containing `why`; with skip_bad the prefetcher must skip
  // exactly that frame.
  void expect_bad(const std::string& file, const std::string& why) const {
    const UmdDataset dataset(options());
    ASSERT_EQ(dataset.frame(0).id, "bowl_01_00000001");
    try {
      dataset.get(0);
      ADD_FAILURE() << "no error for " << file;
    } catch (const BadFrameError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
    // Without skip_bad the prefetcher passes the error on.
    Prefetcher strict(dataset, epoch_order(dataset, nullptr));
    EXPECT_THROW(while (strict.next()) {}, BadFrameError);

    const UmdDataset lenient(options(true));
    Prefetcher prefetch(lenient, epoch_order(lenient, nullptr));
    size_t n = 0;
    while (auto sample = prefetch.next()) {
      EXPECT_NE(sample->id, "bowl_01_00000001");
      ++n;
    }
    EXPECT_EQ(n, lenient.size() - 1);
    EXPECT_EQ(prefetch.skipped(), 1u);
    EXPECT_NE(lenient.bad_frame_summary().find(file), std::string::npos);
    // Stats check every file as well.
    EXPECT_THROW(compute_side_stats(dataset), std::runtime_error);
    const UmdDataset for_stats(options(true));
    const SideStats stats = compute_side_stats(for_stats);
    EXPECT_EQ(stats.bad.size(), 1u);
    EXPECT_EQ(stats.frames, static_cast<int>(for_stats.size()) - 1);
  }
};

void write_matvar(const std::string& path, const char* name, matio_classes cls, matio_types type,
                  std::vector<size_t> dims, void* data) {
  fs::remove(path);
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  matvar_t* var = Mat_VarCreate(name, cls, type, static_cast<int>(dims.size()), dims.data(), data, 0);
  Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE);
  Mat_VarFree(var);
  Mat_Close(mat);
}

// A frame that lost one of its four files is found by the others and named at indexing.
class MissingFile : public ::testing::TestWithParam<int> {};

TEST_P(MissingFile, IsNamedOrSkippedAtIndexing) {
  BadFixture f;
  const std::string files[] = {f.bowl.rgb, f.bowl.depth, f.bowl.label, f.bowl.label_rank};
  const std::string& missing = files[GetParam()];
  fs::remove(missing);
  try {
    UmdDataset dataset(f.options());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  const UmdDataset lenient(f.options(true));
  EXPECT_EQ(lenient.frame(0).id, "bowl_01_00000002");
  EXPECT_EQ(lenient.bad_frames().size(), 1u);
  EXPECT_NE(lenient.bad_frame_summary().find(missing), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(EachOfTheFour, MissingFile, ::testing::Values(0, 1, 2, 3));

TEST(BadInput, CorruptColourImage) {
  BadFixture f;
  std::ofstream(f.bowl.rgb, std::ios::trunc) << "not a jpeg";
  f.expect_bad(f.bowl.rgb, "cannot decode");
}

TEST(BadInput, ColourImageOfTheWrongSize) {
  BadFixture f;
  cv::imwrite(f.bowl.rgb, cv::Mat(kHeight + 1, kWidth, CV_8UC3, cv::Scalar(1, 2, 3)));
  f.expect_bad(f.bowl.rgb, "expected 32x24");
}

TEST(BadInput, DepthOfTheWrongSize) {
  BadFixture f;
  cv::imwrite(f.bowl.depth, cv::Mat(kHeight, kWidth * 2, CV_16U, cv::Scalar(800)));
  f.expect_bad(f.bowl.depth, "is 64x24, expected 32x24");
}

TEST(BadInput, DepthThatIsNotSixteenBit) {
  BadFixture f;
  cv::imwrite(f.bowl.depth, cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(80)));
  f.expect_bad(f.bowl.depth, "16-bit");
}

TEST(BadInput, CorruptDepth) {
  BadFixture f;
  std::ofstream(f.bowl.depth, std::ios::trunc) << "\x89PNG broken";
  f.expect_bad(f.bowl.depth, "cannot decode");
}

// PNG's chunk checksum (CRC-32 of the chunk's type and data), so that a patched header is a valid PNG.
uint32_t png_crc(const std::string& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (const unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void put_big_endian(std::string& b, size_t at, uint32_t value, int bytes) {
  for (int i = bytes - 1; i >= 0; --i, value >>= 8) b[at + i] = static_cast<char>(value & 0xFF);
}

std::string encoded(const std::string& extension, const cv::Mat& image) {
  std::vector<uint8_t> buffer;
  cv::imencode(extension, image, buffer);
  return std::string(buffer.begin(), buffer.end());
}

TEST(BadInput, ImagesWhoseHeaderDeclaresHugeSizesAreRefusedBeforeAnythingIsAllocated) {
  BadFixture f;
  // A valid 16-bit PNG whose header (checksum recomputed) says 40000 x 30000: 2.4 GB once decoded.
  std::string png = encoded(".png", cv::Mat(kHeight, kWidth, CV_16U, cv::Scalar(800)));
  ASSERT_EQ(declared_image_size(png), cv::Size(kWidth, kHeight));
  put_big_endian(png, 16, 40000, 4);
  put_big_endian(png, 20, 30000, 4);
  put_big_endian(png, 29, png_crc(png.substr(12, 17)), 4);
  ASSERT_EQ(declared_image_size(png), cv::Size(40000, 30000));
  std::ofstream(f.bowl.depth, std::ios::binary | std::ios::trunc) << png;
  f.expect_bad(f.bowl.depth, "declares 40000x30000 pixels");

  // A JPEG whose start-of-frame says 65000 x 65000.
  std::string jpeg = encoded(".jpg", cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(10, 20, 30)));
  ASSERT_EQ(declared_image_size(jpeg), cv::Size(kWidth, kHeight));
  const size_t sof = jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  put_big_endian(jpeg, sof + 5, 65000, 2);
  put_big_endian(jpeg, sof + 7, 65000, 2);
  std::ofstream(f.bowl.rgb, std::ios::binary | std::ios::trunc) << jpeg;
  f.expect_bad(f.bowl.rgb, "declares 65000x65000 pixels");
  EXPECT_EQ(declared_image_size("GIF89a"), std::nullopt);
}

TEST(BadInput, LabelWithoutGtLabel) {
  BadFixture f;
  std::vector<uint8_t> data(kWidth * kHeight, 1);
  write_matvar(f.bowl.label, "labels", MAT_C_UINT8, MAT_T_UINT8, {kHeight, kWidth}, data.data());
  f.expect_bad(f.bowl.label, "no variable 'gt_label'");
}

TEST(BadInput, LabelOfTheWrongSize) {
  BadFixture f;
  std::vector<uint8_t> data(kWidth * kHeight, 1);
  write_matvar(f.bowl.label, "gt_label", MAT_C_UINT8, MAT_T_UINT8, {kWidth, kHeight}, data.data());  // transposed
  f.expect_bad(f.bowl.label, "gt_label is 32x24, expected 24x32");
}

TEST(BadInput, LabelOfTheWrongType) {
  BadFixture f;
  std::vector<char> data(kWidth * kHeight, 'a');
  write_matvar(f.bowl.label, "gt_label", MAT_C_CHAR, MAT_T_UINT8, {kHeight, kWidth}, data.data());
  f.expect_bad(f.bowl.label, "not a numeric array");
}

TEST(BadInput, LabelWithoutAnyObject) {
  BadFixture f;
  std::vector<uint8_t> data(kWidth * kHeight, 0);
  write_matvar(f.bowl.label, "gt_label", MAT_C_UINT8, MAT_T_UINT8, {kHeight, kWidth}, data.data());
  f.expect_bad(f.bowl.label, "no object pixels");
}

TEST(BadInput, CorruptLabelFile) {
  BadFixture f;
  std::ofstream(f.bowl.label, std::ios::trunc) << "MATLAB 5.0 MAT-file, but truncated";
  f.expect_bad(f.bowl.label, "");
}

TEST(BadInput, RanksWithTheWrongNumberOfPlanes) {
  BadFixture f;
  std::vector<double> data(kWidth * kHeight * 6, 0.0);
  write_matvar(f.bowl.label_rank, "gt_label", MAT_C_DOUBLE, MAT_T_DOUBLE, {kHeight, kWidth, 6}, data.data());
  f.expect_bad(f.bowl.label_rank, "expected 24x32x7");
}

TEST(BadInput, ARealSizedLoaderRejectsSmallFrames) {
  BadFixture f;
  DatasetOptions o = f.options();
  o.expected_width = kUmdWidth;
  o.expected_height = kUmdHeight;
  const UmdDataset dataset(o);
  try {
    dataset.get(0);
    ADD_FAILURE() << "no error";
  } catch (const BadFrameError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 640x480"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace affctx::datasets
