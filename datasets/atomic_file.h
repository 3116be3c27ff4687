// Atomic file writes: a file is written under a temporary name in its own folder and renamed into place, so a
// reader never sees half a file and a crash leaves the old file (or none) behind.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace affctx::datasets {

// Calls write(temp_path) to create a temporary file beside `path`, then renames it to `path`. If write throws,
// the temporary file is removed and the exception propagates; `path` is untouched.
void write_atomically(const std::string& path, const std::function<void(const std::string& temp_path)>& write);

// Writes `bytes` to `path` atomically; throws std::runtime_error naming the file on an I/O error.
void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes);

}  // namespace affctx::datasets
