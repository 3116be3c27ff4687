#include "datasets/contact_sheet.h"

#include "datasets/label_overlay.h"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "datasets/umd_format.h"

namespace affctx::datasets {

cv::Mat make_contact_sheet(const std::vector<ContactSheetEntry>& entries, int columns, int thumb_width) {
  if (entries.empty()) throw std::invalid_argument("make_contact_sheet: no entries");
  columns = std::max(1, std::min(columns, static_cast<int>(entries.size())));
  const cv::Size frame = entries[0].bgr.size();
  const int thumb_height = std::max(1, thumb_width * frame.height / frame.width);
  const int caption = 16, rows = (static_cast<int>(entries.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * (thumb_height + caption), columns * thumb_width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < entries.size(); ++i) {
    const ContactSheetEntry& entry = entries[i];
    if (entry.bgr.empty()) continue;
    const cv::Mat overlay = render_label_overlay(entry.bgr, entry.label);
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    const cv::Rect cell(col * thumb_width, row * (thumb_height + caption), thumb_width, thumb_height);
    cv::resize(overlay, sheet(cell), cell.size(), 0, 0, cv::INTER_AREA);
    cv::putText(sheet, entry.title, {cell.x + 3, cell.y + thumb_height + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return sheet;
}

void write_contact_sheet(const std::string& path, const std::vector<ContactSheetEntry>& entries, int columns,
                         int thumb_width) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", make_contact_sheet(entries, columns, thumb_width), png))
    throw std::runtime_error("cannot encode the contact sheet '" + path + "'");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace affctx::datasets
