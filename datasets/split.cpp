#include "datasets/split.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/random.h"
#include "datasets/umd_format.h"

namespace affctx::datasets {

Side parse_side(const std::string& text) {
  if (text == "train") return Side::kTrain;
  if (text == "test") return Side::kTest;
  throw std::invalid_argument("unknown split side '" + text + "' (expected train or test)");
}

std::string side_name(Side side) { return side == Side::kTrain ? "train" : "test"; }

ToolSplit read_split_file(const std::string& path, const std::set<std::string>& known_tools) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("'" + path + "': cannot open split file");
  ToolSplit split;
  split.source = path;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    const auto where = [&] { return "'" + path + "' line " + std::to_string(line_number) + ": "; };
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string side, tool, extra;
    if (!(fields >> side)) continue;  // blank
    if (!(fields >> tool) || (fields >> extra) || (side != "1" && side != "2"))
      throw std::runtime_error(where() + "expected '<1|2> <tool>_<NN>', got '" + line + "'");
    try {
      parse_tool_name(tool);
    } catch (const std::exception& e) {
      throw std::runtime_error(where() + e.what());
    }
    if (!known_tools.count(tool)) throw std::runtime_error(where() + "unknown tool '" + tool + "' (not in tools/)");
    auto& mine = side == "1" ? split.train : split.test;
    const auto& other = side == "1" ? split.test : split.train;
    if (other.count(tool)) throw std::runtime_error(where() + "tool '" + tool + "' is on both sides of the split");
    mine.insert(tool);
  }
  return split;
}

ToolSplit paper_category_split(const std::vector<std::string>& tools) {
  ToolSplit split;
  split.source = "built-in category lists";
  const auto& train = paper_train_categories();
  for (const auto& tool : tools) {
    const std::string category = parse_tool_name(tool).category;
    (std::find(train.begin(), train.end(), category) != train.end() ? split.train : split.test).insert(tool);
  }
  return split;
}

std::vector<size_t> select_split(const std::string& root, const FrameIndex& index, const SplitOptions& options,
                                 Side side) {
  std::vector<size_t> selected;
  if (options.name == "image") {
    if (!(options.image_test_fraction >= 0.0 && options.image_test_fraction <= 1.0))
      throw std::runtime_error("image split: test fraction " + std::to_string(options.image_test_fraction) +
                               " is not in [0, 1]");
    // Fisher-Yates over the sorted frame list driven by raw mt19937_64 output, which the standard fixes (unlike
    // std::shuffle and the distributions), so a seed gives the same split with every standard library.
    std::vector<size_t> order(index.frames.size());
    std::iota(order.begin(), order.end(), size_t{0});
    Rng rng(options.image_seed);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.next() % i]);
    const size_t n_test = static_cast<size_t>(std::llround(options.image_test_fraction * order.size()));
    if (side == Side::kTest) {
      selected.assign(order.begin(), order.begin() + n_test);
    } else {
      selected.assign(order.begin() + n_test, order.end());
    }
    std::sort(selected.begin(), selected.end());
    return selected;
  }

  const std::set<std::string> known(index.tools.begin(), index.tools.end());
  const std::string instance_file = (std::filesystem::path(root) / kInstanceSplitFile).string();
  const std::string novel_file = (std::filesystem::path(root) / kNovelSplitFile).string();
  ToolSplit split;
  if (options.name == "category") {
    split = std::filesystem::exists(novel_file) ? read_split_file(novel_file, known) : paper_category_split(index.tools);
  } else if (options.name == "instance" || options.name == "novel") {
    const std::string& file = options.name == "instance" ? instance_file : novel_file;
    if (!std::filesystem::exists(file))
      throw std::runtime_error("split '" + options.name + "' needs '" + file + "', which does not exist");
    split = read_split_file(file, known);
  } else {
    throw std::runtime_error("unknown split '" + options.name + "' (expected category, instance, novel or image)");
  }
  const auto& tools = side == Side::kTrain ? split.train : split.test;
  for (size_t i = 0; i < index.frames.size(); ++i) {
    if (tools.count(index.frames[i].tool)) selected.push_back(i);
  }
  return selected;
}

}  // namespace affctx::datasets
