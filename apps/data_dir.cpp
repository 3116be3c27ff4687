#include "apps/data_dir.h"

#include <string>
#include <vector>

#include "eval/tables.h"

namespace affctx::apps {

std::filesystem::path published_data_dir(const std::filesystem::path& data_dir) {
  if (!data_dir.empty()) return data_dir;
  std::vector<std::filesystem::path> dirs;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "share" / "affctx" / "data");
    dirs.push_back(exe.parent_path().parent_path() / "share" / "affctx" / "data");
  }
  dirs.push_back(std::filesystem::path(AFFCTX_INSTALLED_DATA_DIR) / "data");  // CMake installs eval/data there
  dirs.push_back(std::filesystem::path(AFFCTX_INSTALLED_DATA_DIR));
  return eval::find_data_dir(dirs);
}

}  // namespace affctx::apps
