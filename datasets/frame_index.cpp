#include "datasets/frame_index.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "datasets/umd_format.h"

namespace affctx::datasets {

namespace fs = std::filesystem;

FrameIndex index_frames(const std::string& root, bool skip_bad) {
  const fs::path tools_dir = fs::path(root) / kToolsDir;
  if (!fs::is_directory(tools_dir)) throw std::runtime_error("'" + tools_dir.string() + "': no such folder");
  FrameIndex index;
  const auto bad = [&](const std::string& what) {
    if (!skip_bad) throw std::runtime_error(what);
    index.incomplete.push_back(what);
  };

  std::vector<fs::path> tool_dirs;
  for (const auto& entry : fs::directory_iterator(tools_dir)) {
    if (entry.is_directory()) tool_dirs.push_back(entry.path());
  }
  std::sort(tool_dirs.begin(), tool_dirs.end());
  for (const auto& dir : tool_dirs) {
    const std::string tool = dir.filename().string();
    ToolName name;
    try {
      name = parse_tool_name(tool);
    } catch (const std::exception& e) {
      bad("'" + dir.string() + "': " + e.what());
      continue;
    }
    index.tools.push_back(tool);
    // A frame is named by any of its four files, so a frame that lost one of them (even its colour image) is
    // still found and reported.
    const std::string prefix = tool + "_";
    std::set<int> frame_numbers;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string file = entry.path().filename().string();
      for (const char* suffix : {"_rgb.jpg", "_depth.png", "_label.mat", "_label_rank.mat"}) {
        const size_t suffix_size = std::strlen(suffix);
        if (file.size() <= prefix.size() + suffix_size || file.compare(0, prefix.size(), prefix) != 0 ||
            file.compare(file.size() - suffix_size, suffix_size, suffix) != 0)
          continue;
        const std::string number = file.substr(prefix.size(), file.size() - prefix.size() - suffix_size);
        if (!number.empty() && std::all_of(number.begin(), number.end(), ::isdigit))
          frame_numbers.insert(std::stoi(number));
      }
    }
    for (int frame : frame_numbers) {
      const FramePaths paths = frame_paths(root, tool, frame);
      bool complete = true;
      for (const std::string* file : {&paths.rgb, &paths.depth, &paths.label, &paths.label_rank}) {
        if (!fs::is_regular_file(*file)) {
          bad("'" + *file + "': missing file");
          complete = false;
          break;
        }
      }
      if (complete)
        index.frames.push_back({frame_stem(tool, frame), tool, name.category, category_index(name.category), frame});
    }
  }
  return index;
}

}  // namespace affctx::datasets
