// A contact sheet: one thumbnail per tool with its label map overlaid in the paper's colours, so people can see
// at a glance what a dataset holds.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace affctx::datasets {

struct ContactSheetEntry {
  std::string title;  // printed under the thumbnail
  cv::Mat bgr;        // CV_8UC3
  cv::Mat label;      // CV_8U, same size, 0..7
};

// The sheet as an image: `columns` thumbnails per row, each `thumb_width` wide.
cv::Mat make_contact_sheet(const std::vector<ContactSheetEntry>& entries, int columns, int thumb_width);
// Writes it as PNG atomically; throws std::runtime_error naming the file on failure.
void write_contact_sheet(const std::string& path, const std::vector<ContactSheetEntry>& entries, int columns,
                         int thumb_width);

}  // namespace affctx::datasets
