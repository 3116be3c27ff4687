#include "datasets/umd_format.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace affctx::datasets {

const std::vector<CategoryInfo>& umd_categories() {
  static const std::vector<CategoryInfo> categories = {
      {"bowl", {kContain}, 2639},
      {"cup", {kContain, kWrapGrasp}, 1555},
      {"hammer", {kGrasp, kPound}, 1116},
      {"knife", {kGrasp, kCut}, 3448},
      {"ladle", {kGrasp, kContain}, 1496},
      {"mallet", {kGrasp, kPound}, 1141},
      {"mug", {kGrasp, kContain, kWrapGrasp}, 5250},
      {"pot", {kContain, kWrapGrasp}, 485},
      {"saw", {kGrasp, kCut}, 895},
      {"scissors", {kGrasp, kCut}, 2094},
      {"scoop", {kGrasp, kScoop}, 595},
      {"shears", {kGrasp, kCut}, 613},
      {"shovel", {kGrasp, kSupport}, 428},
      {"spoon", {kGrasp, kScoop}, 2869},
      {"tenderizer", {kGrasp, kPound}, 638},
      {"trowel", {kGrasp, kScoop}, 1264},
      {"turner", {kGrasp, kSupport}, 2317},
  };
  return categories;
}

int category_index(const std::string& name) {
  const auto& categories = umd_categories();
  for (size_t i = 0; i < categories.size(); ++i) {
    if (categories[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::array<float, kNumAffordances> category_attributes(int category) {
  std::array<float, kNumAffordances> attributes{};
  for (int id : umd_categories().at(category).affordances) attributes[id - 1] = 1.f;
  return attributes;
}

const std::vector<std::string>& paper_train_categories() {
  static const std::vector<std::string> names = {"bowl", "hammer", "knife", "mallet",
                                                 "mug",  "scissors", "spoon", "turner"};
  return names;
}

const std::vector<std::string>& paper_test_categories() {
  static const std::vector<std::string> names = {"cup",    "ladle",  "pot",        "saw",   "scoop",
                                                 "shears", "shovel", "tenderizer", "trowel"};
  return names;
}

std::string ToolName::str() const {
  char number[16];
  std::snprintf(number, sizeof(number), "%02d", instance);
  return category + "_" + number;
}

ToolName parse_tool_name(const std::string& text) {
  const auto underscore = text.rfind('_');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("'" + text + "' is not a UMD tool name <category>_<NN>: " + why);
  };
  if (underscore == std::string::npos || underscore == 0) throw bad("no '_'");
  const std::string digits = text.substr(underscore + 1);
  if (digits.size() < 2 || !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw bad("the instance number is not two or more digits");
  ToolName tool{text.substr(0, underscore), std::stoi(digits)};
  if (category_index(tool.category) < 0) throw bad("unknown category '" + tool.category + "'");
  return tool;
}

std::string frame_stem(const std::string& tool, int frame) {
  char number[16];
  std::snprintf(number, sizeof(number), "%08d", frame);
  return tool + "_" + number;
}

FramePaths frame_paths(const std::string& root, const std::string& tool, int frame) {
  const std::string base = (std::filesystem::path(root) / kToolsDir / tool / frame_stem(tool, frame)).string();
  return {base + "_rgb.jpg", base + "_depth.png", base + "_label.mat", base + "_label_rank.mat"};
}

std::string beside_rgb(const std::string& rgb_path, const std::string& suffix) {
  for (const std::string tail : {"_rgb.jpg", "_rgb.png"})
    if (rgb_path.size() > tail.size() && rgb_path.compare(rgb_path.size() - tail.size(), tail.size(), tail) == 0)
      return rgb_path.substr(0, rgb_path.size() - tail.size()) + suffix;
  return "";
}

std::string resolve_dataset_root(const std::string& dir) {
  namespace fs = std::filesystem;
  if (fs::is_directory(fs::path(dir) / kToolsDir)) return dir;
  const fs::path nested = fs::path(dir) / "part-affordance-dataset";
  if (fs::is_directory(nested / kToolsDir)) return nested.string();
  throw std::runtime_error("'" + dir + "' is not a UMD part-affordance dataset: it has no tools/ folder " +
                           "(nor part-affordance-dataset/tools/)");
}

}  // namespace affctx::datasets
