// Atomic file replacement: write to a temporary file in the destination's folder, then rename it over the
// destination, so readers see either the old file or the complete new one, never a partial write.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace affctx {
namespace train {

// Calls write(temp_path) and renames temp_path onto `path`. When write throws, the temporary file is removed, the
// destination is untouched, and the exception propagates. The temporary name is "<path>.tmp.<pid>".
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write);

// Writes `bytes` to `path` atomically; throws std::runtime_error naming the file on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

}  // namespace train
}  // namespace affctx
