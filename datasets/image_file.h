// Reading an image file that another program wrote (a camera's frames, a dataset, a labeller's output). The size its
// header declares is checked before anything is decoded, so a corrupt or hostile file cannot make the reader
// allocate gigabytes from two numbers; a missing file or bytes that do not decode are an error naming the file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace affctx::datasets {

// The most pixels an image may declare: an 8K x 8K frame (a UMD frame has 0.3 million, a 4K camera 8.3 million).
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 26;

// The width and height a PNG or JPEG header declares; nullopt for another format, or a header too short to say.
std::optional<cv::Size> declared_image_size(const std::string& bytes);

// `path` decoded with cv::imdecode's `flags` (cv::IMREAD_COLOR, cv::IMREAD_UNCHANGED, ...). Throws
// std::runtime_error "'<path>': ..." naming `what` ("the colour image") for a missing or unreadable file, a declared
// size over kMaxImagePixels, or bytes OpenCV cannot decode.
cv::Mat read_image_file(const std::string& path, int flags, const std::string& what);

}  // namespace affctx::datasets
