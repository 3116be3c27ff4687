// Atomic file writes, for every file the project writes (datasets, caches, weights, checkpoints, logs, reports):
// the data goes to a temporary file in the destination's own folder, which is then renamed into place, so a
// reader sees the old file or the complete new one, never half a file, and a crash leaves the old file behind.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace affctx {

// Calls write(temp_path) to create a temporary beside `path` (".tmp.<pid>.<n>.<file name>", so the extension
// that OpenCV or HDF5 tools go by is kept, and concurrent writers never share a name), then renames it to `path`.
// If write throws or the rename fails, the temporary is removed, `path` is untouched and the error propagates
// (std::runtime_error naming both files for a failed rename).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write);

// Writes `bytes` to `path` atomically, creating the parent folder; throws std::runtime_error naming the file.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// The whole file, as bytes; throws std::runtime_error "cannot read <what> <file>".
std::string read_file_bytes(const std::filesystem::path& path, const std::string& what = "the file");

}  // namespace affctx
