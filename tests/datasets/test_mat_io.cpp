// A tiny UMD-format fixture written with matio directly (not through our writer), in v5 and v7.3, and in the
// classes MATLAB may have used, read back through the loader's functions.
#include <gtest/gtest.h>

#include <fstream>

#include <matio.h>

#include "datasets/mat_io.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;

// Writes `name` with column-major data of `cls` (double or uint8), dims rows x cols [x planes].
template <typename T>
void write_fixture(const std::string& path, mat_ft version, const char* name, matio_classes cls, matio_types type,
                   std::vector<size_t> dims, std::vector<T> column_major) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr);
  matvar_t* var = Mat_VarCreate(name, cls, type, static_cast<int>(dims.size()), dims.data(), column_major.data(), 0);
  ASSERT_NE(var, nullptr);
  ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(var);
  Mat_Close(mat);
}

// The value at (r, c, k) of the fixture: distinct along each axis so a transposed read cannot pass.
int fixture_label(int r, int c) { return (r * 3 + c) % 8; }
int fixture_rank(int r, int c, int k) { return (r + 2 * c + k) % 10; }

class MatFixture : public ::testing::TestWithParam<mat_ft> {};

TEST_P(MatFixture, LabelAndRanksReadBackInRowMajorOrder) {
  TempDir dir;
  const int rows = 3, cols = 5;
  std::vector<uint8_t> label(rows * cols);
  std::vector<double> ranks(rows * cols * 7);  // MATLAB often keeps ranks as double
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) {
      label[r + c * rows] = static_cast<uint8_t>(fixture_label(r, c));
      for (int k = 0; k < 7; ++k) ranks[r + c * rows + k * rows * cols] = fixture_rank(r, c, k);
    }
  const std::string label_path = dir / "x_label.mat", rank_path = dir / "x_label_rank.mat";
  write_fixture(label_path, GetParam(), "gt_label", MAT_C_UINT8, MAT_T_UINT8, {rows, cols}, label);
  write_fixture(rank_path, GetParam(), "gt_label", MAT_C_DOUBLE, MAT_T_DOUBLE, {rows, cols, 7}, ranks);

  const cv::Mat read_label = read_label_mat(label_path, rows, cols);
  const std::vector<cv::Mat> read_ranks = read_rank_mat(rank_path, rows, cols);
  ASSERT_EQ(read_label.rows, rows);
  ASSERT_EQ(read_label.cols, cols);
  ASSERT_EQ(read_ranks.size(), 7u);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      EXPECT_EQ(read_label.at<uint8_t>(r, c), fixture_label(r, c)) << r << "," << c;
      for (int k = 0; k < 7; ++k) EXPECT_EQ(read_ranks[k].at<uint8_t>(r, c), fixture_rank(r, c, k));
    }
}

TEST_P(MatFixture, OurWriterRoundTrips) {
  TempDir dir;
  cv::Mat label(4, 6, CV_8U);
  std::vector<cv::Mat> ranks(7);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 6; ++c) label.at<uint8_t>(r, c) = static_cast<uint8_t>(fixture_label(r, c));
  for (int k = 0; k < 7; ++k) {
    ranks[k] = cv::Mat(4, 6, CV_8U);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 6; ++c) ranks[k].at<uint8_t>(r, c) = static_cast<uint8_t>(fixture_rank(r, c, k));
  }
  const MatVersion version = GetParam() == MAT_FT_MAT73 ? MatVersion::kV73 : MatVersion::kV5;
  write_label_mat(dir / "l.mat", label, version);
  write_rank_mat(dir / "r.mat", ranks, version);
  EXPECT_EQ(cv::countNonZero(read_label_mat(dir / "l.mat", 4, 6) != label), 0);
  const auto back = read_rank_mat(dir / "r.mat", 4, 6);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(cv::countNonZero(back[k] != ranks[k]), 0) << k;
}

INSTANTIATE_TEST_SUITE_P(V5AndV73, MatFixture, ::testing::Values(MAT_FT_MAT5, MAT_FT_MAT73),
                         [](const auto& info) { return info.param == MAT_FT_MAT73 ? "v73" : "v5"; });

// The error message of f(), or "" when it does not throw.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST_P(MatFixture, BadFilesAreErrorsNamingTheFile) {
  TempDir dir;
  const mat_ft version = GetParam();
  const std::string missing = dir / "missing.mat";
  EXPECT_NE(error_of([&] { read_label_mat(missing, 2, 2); }).find(missing), std::string::npos);

  const std::string corrupt = dir / "corrupt.mat";
  std::ofstream(corrupt) << "this is not a MATLAB file at all, just some text that is long enough to be a header";
  EXPECT_NE(error_of([&] { read_label_mat(corrupt, 2, 2); }).find(corrupt), std::string::npos);

  const std::string other_name = dir / "other.mat";
  write_fixture<uint8_t>(other_name, version, "labels", MAT_C_UINT8, MAT_T_UINT8, {2, 2}, {0, 1, 2, 3});
  const std::string no_var = error_of([&] { read_label_mat(other_name, 2, 2); });
  EXPECT_NE(no_var.find(other_name), std::string::npos);
  EXPECT_NE(no_var.find("gt_label"), std::string::npos);

  const std::string wrong_size = dir / "size.mat";
  write_fixture<uint8_t>(wrong_size, version, "gt_label", MAT_C_UINT8, MAT_T_UINT8, {2, 2}, {0, 1, 2, 3});
  const std::string size_error = error_of([&] { read_label_mat(wrong_size, 480, 640); });
  EXPECT_NE(size_error.find(wrong_size), std::string::npos);
  EXPECT_NE(size_error.find("480x640"), std::string::npos);
  EXPECT_NE(error_of([&] { read_rank_mat(wrong_size, 2, 2); }).find("x7"), std::string::npos);

  const std::string fraction = dir / "fraction.mat";
  write_fixture<double>(fraction, version, "gt_label", MAT_C_DOUBLE, MAT_T_DOUBLE, {2, 2}, {0, 1.5, 2, 3});
  EXPECT_NE(error_of([&] { read_label_mat(fraction, 2, 2); }).find("not an integer"), std::string::npos);

  const std::string out_of_range = dir / "range.mat";
  write_fixture<uint8_t>(out_of_range, version, "gt_label", MAT_C_UINT8, MAT_T_UINT8, {2, 2}, {0, 1, 9, 3});
  EXPECT_NE(error_of([&] { read_label_mat(out_of_range, 2, 2); }).find("0..7"), std::string::npos);

  const std::string text = dir / "text.mat";
  write_fixture<char>(text, version, "gt_label", MAT_C_CHAR, MAT_T_UINT8, {1, 4}, {'a', 'b', 'c', 'd'});
  EXPECT_NE(error_of([&] { read_label_mat(text, 1, 4); }).find("numeric"), std::string::npos);

  const std::string complex = dir / "complex.mat";
  {
    std::vector<double> re{0, 1, 2, 3}, im{0, 0, 0, 1};
    mat_complex_split_t z{re.data(), im.data()};
    size_t dims[2] = {2, 2};
    mat_t* mat = Mat_CreateVer(complex.c_str(), nullptr, version);
    ASSERT_NE(mat, nullptr);
    matvar_t* var = Mat_VarCreate("gt_label", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX);
    ASSERT_NE(var, nullptr);
    ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(var);
    Mat_Close(mat);
  }
  const std::string complex_error = error_of([&] { read_label_mat(complex, 2, 2); });
  EXPECT_NE(complex_error.find(complex), std::string::npos);
  EXPECT_NE(complex_error.find("complex"), std::string::npos) << complex_error;
}

}  // namespace
}  // namespace affctx::datasets
