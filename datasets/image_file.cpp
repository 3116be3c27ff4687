#include "datasets/image_file.h"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"

namespace affctx::datasets {

namespace {

uint32_t big_endian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

std::optional<cv::Size> as_size(uint32_t width, uint32_t height) {
  constexpr uint32_t kIntMax = 0x7fffffff;
  return cv::Size(static_cast<int>(std::min(width, kIntMax)), static_cast<int>(std::min(height, kIntMax)));
}

// A JPEG's size is in its first start-of-frame segment (SOF0..SOF15 but DHT, JPG and DAC, which share the range).
std::optional<cv::Size> jpeg_size(const std::string& b) {
  size_t at = 2;
  while (at + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
    const unsigned char marker = static_cast<unsigned char>(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD9)) {  // no length follows
      at += 2;
      continue;
    }
    const size_t length = big_endian(b, at + 2, 2);
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (at + 9 > b.size()) return std::nullopt;
      return as_size(big_endian(b, at + 7, 2), big_endian(b, at + 5, 2));
    }
    if (length < 2) return std::nullopt;
    at += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::optional<cv::Size> declared_image_size(const std::string& b) {
  static const std::string kPng("\x89PNG\r\n\x1a\n", 8);
  if (b.size() >= 24 && b.compare(0, 8, kPng) == 0 && b.compare(12, 4, "IHDR") == 0)
    return as_size(big_endian(b, 16, 4), big_endian(b, 20, 4));
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8)
    return jpeg_size(b);
  return std::nullopt;
}

cv::Mat read_image_file(const std::string& path, int flags, const std::string& what) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error("'" + path + "': missing file (" + what + ")");
  const std::string bytes = read_file_bytes(path, what);
  if (const auto size = declared_image_size(bytes);
      size && static_cast<int64_t>(size->width) * size->height > kMaxImagePixels) {
    throw std::runtime_error("'" + path + "': " + what + " declares " + std::to_string(size->width) + "x" +
                             std::to_string(size->height) + " pixels, more than the " +
                             std::to_string(kMaxImagePixels / 1'000'000) + " million an image may have (corrupt?)");
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) throw std::runtime_error("'" + path + "': " + what + " is over 2 GB");
  const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  cv::Mat image = bytes.empty() ? cv::Mat() : cv::imdecode(encoded, flags);
  if (image.empty()) throw std::runtime_error("'" + path + "': cannot decode " + what + " (not an image, or corrupt)");
  return image;
}

}  // namespace affctx::datasets
