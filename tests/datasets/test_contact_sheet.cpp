#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/contact_sheet.h"
#include "datasets/umd_format.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

TEST(ContactSheet, ThumbnailsInAGridWithLabelsInThePapersColours) {
  std::vector<ContactSheetEntry> entries;
  for (int i = 0; i < 5; ++i) {
    ContactSheetEntry e{"tool_0" + std::to_string(i), cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)),
                        cv::Mat(48, 64, CV_8U, cv::Scalar(0))};
    e.label(cv::Rect(0, 0, 32, 48)).setTo(kGrasp);  // left half grasp
    entries.push_back(e);
  }
  const cv::Mat sheet = make_contact_sheet(entries, 3, 64);
  EXPECT_EQ(sheet.cols, 3 * 64);
  EXPECT_EQ(sheet.rows, 2 * (48 + 16));
  // Grasp is red: half of it over black shows as (0, 0, 128) in BGR; the right half stays black.
  const cv::Vec3b grasp = sheet.at<cv::Vec3b>(10, 10), background = sheet.at<cv::Vec3b>(10, 50);
  EXPECT_EQ(grasp[2], (affordance_colours_rgb()[kGrasp][0] + 1) / 2);
  EXPECT_LT(grasp[1], 20);
  EXPECT_EQ(background, cv::Vec3b(0, 0, 0));
  // The sixth cell is empty (white).
  EXPECT_EQ(sheet.at<cv::Vec3b>(64 + 10, 2 * 64 + 10), cv::Vec3b(255, 255, 255));
}

TEST(UmdRoot, FoundDirectlyOrOneFolderDown) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "part-affordance-dataset/tools");
  EXPECT_EQ(resolve_dataset_root(dir.path()), dir / "part-affordance-dataset");
  EXPECT_EQ(resolve_dataset_root(dir / "part-affordance-dataset"), dir / "part-affordance-dataset");
  EXPECT_THROW(resolve_dataset_root(dir / "nowhere"), std::runtime_error);
}

}  // namespace
}  // namespace affctx::datasets
