#include "planning/association.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/json_file.h"
#include "datasets/umd_format.h"

namespace affctx::arm {

std::vector<ClassDetection> read_class_detections(const std::filesystem::path& file) {
  const nlohmann::json j = read_json_file(file, "the class detections");
  const nlohmann::json& list = j.is_object() && j.contains("detections") ? j["detections"] : j;
  if (!list.is_array())
    throw std::runtime_error(file.string() + ": expected an array of detections or an object with \"detections\"");
  std::vector<ClassDetection> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = file.string() + ": detection " + std::to_string(i) + ": ";
    const nlohmann::json& d = list[i];
    if (!d.is_object() || !d.contains("class") || !d.contains("box") || !d.contains("score"))
      throw std::runtime_error(where + "needs \"class\", \"box\" and \"score\"");
    ClassDetection c;
    if (!d["class"].is_string()) throw std::runtime_error(where + "\"class\" is not a string");
    c.category = d["class"].get<std::string>();
    std::transform(c.category.begin(), c.category.end(), c.category.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    const nlohmann::json& b = d["box"];
    if (!b.is_array() || b.size() != 4 || !std::all_of(b.begin(), b.end(), [](const auto& v) { return v.is_number(); }))
      throw std::runtime_error(where + "\"box\" is not [x1, y1, x2, y2]");
    for (int k = 0; k < 4; ++k) c.box[k] = b[k].get<float>();
    if (!std::all_of(c.box.begin(), c.box.end(), [](float v) { return std::isfinite(v); }) || c.box[2] < c.box[0] ||
        c.box[3] < c.box[1])
      throw std::runtime_error(where + "\"box\" needs finite corners with x2 >= x1 and y2 >= y1");
    if (!d["score"].is_number()) throw std::runtime_error(where + "\"score\" is not a number");
    c.score = d["score"].get<float>();
    if (!(c.score >= 0 && c.score <= 1)) throw std::runtime_error(where + "\"score\" is outside [0, 1]");
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ClassDetection> class_detections(const train::Prediction& prediction) {
  std::vector<ClassDetection> classes;
  for (const auto& o : prediction.objects)
    if (o.category >= 0)
      classes.push_back({datasets::umd_categories().at(static_cast<size_t>(o.category)).name, o.box, o.objectness});
  return classes;
}

Association associate(const std::vector<Box>& objects, const std::vector<ClassDetection>& classes,
                      const AssociationOptions& o) {
  if (!(o.min_iou > 0 && o.min_iou <= 1)) throw std::invalid_argument("association: min_iou must be in (0, 1]");
  if (!(o.max_size_ratio >= 1)) throw std::invalid_argument("association: max_size_ratio must be >= 1");
  if (!(o.min_score >= 0 && o.min_score <= 1)) throw std::invalid_argument("association: min_score must be in [0, 1]");
  std::vector<std::tuple<float, int, int>> pairs;  // iou, object, class
  for (size_t i = 0; i < objects.size(); ++i)
    for (size_t k = 0; k < classes.size(); ++k) {
      if (classes[k].score < o.min_score) continue;
      const float iou = box_iou(objects[i], classes[k].box);
      const double a = box_area(objects[i]), b = box_area(classes[k].box);
      if (iou < o.min_iou || std::max(a, b) > o.max_size_ratio * std::min(a, b)) continue;
      pairs.emplace_back(iou, static_cast<int>(i), static_cast<int>(k));
    }
  // Highest IoU first; ties by index, so the result does not depend on the sort's stability.
  std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
    if (std::get<0>(x) != std::get<0>(y)) return std::get<0>(x) > std::get<0>(y);
    return std::make_pair(std::get<1>(x), std::get<2>(x)) < std::make_pair(std::get<1>(y), std::get<2>(y));
  });
  Association result;
  result.class_of_object.assign(objects.size(), -1);
  result.iou.assign(objects.size(), 0.f);
  std::vector<bool> class_used(classes.size(), false);
  for (const auto& [iou, i, k] : pairs) {
    if (result.class_of_object[i] >= 0 || class_used[k]) continue;
    result.class_of_object[i] = k;
    result.iou[i] = iou;
    class_used[k] = true;
  }
  for (size_t i = 0; i < objects.size(); ++i)
    if (result.class_of_object[i] < 0) result.unmatched_objects.push_back(static_cast<int>(i));
  for (size_t k = 0; k < classes.size(); ++k)
    if (!class_used[k]) result.unmatched_classes.push_back(static_cast<int>(k));
  return result;
}

train::Predictor load_class_detector(const std::filesystem::path& run, const std::string& what) {
  train::Predictor detector = train::Predictor::from_run(run);
  if (detector.model().config().detector != "classes")
    throw std::invalid_argument(what + " " + run.string() + " is not a class-aware model (model.detector: classes)");
  return detector;
}

}  // namespace affctx::arm
