// Where the published numbers (eval/data: paper_tables.csv, paper_manipulation.csv) travel with the binary.
#pragma once

#include <filesystem>

namespace affctx::apps {

// The folder holding eval/data's files: beside the binary in a build tree, in ../share in an install, or where
// `make install` put them; `data_dir` when not empty. Throws std::runtime_error listing where it looked.
std::filesystem::path published_data_dir(const std::filesystem::path& data_dir = {});

}  // namespace affctx::apps
