#include "eval/prediction_io.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "datasets/frame_io.h"
#include "datasets/image_file.h"
#include "core/json_file.h"
#include "datasets/umd_format.h"
#include "eval/protocol.h"
#include "eval/report.h"

namespace affctx::eval {
namespace {

// A class-aware model's category index (layers' kNumObjectCategories = the datasets' 17, in the same order).
const std::string& category_name(int category) { return datasets::umd_categories().at(category).name; }

}  // namespace

nlohmann::json prediction_to_json(const train::Prediction& prediction, const PredictionSource& source) {
  nlohmann::json j;
  j["format"] = "affctx-detections-1";
  j["image"] = source.image;
  j["depth"] = source.depth;
  j["weights"] = source.weights;
  j["width"] = prediction.label.cols;
  j["height"] = prediction.label.rows;
  const cv::Rect& w = prediction.zoom_window;
  j["zoom_window"] = w.empty() ? nlohmann::json(nullptr) : nlohmann::json({w.x, w.y, w.width, w.height});
  j["support_plane_found"] = prediction.support_plane_found;
  j["seconds"] = prediction.seconds;
  j["detections"] = nlohmann::json::array();
  for (const train::PredictedObject& object : prediction.objects) {
    nlohmann::json d;
    d["box"] = {object.box[0], object.box[1], object.box[2], object.box[3]};
    if (object.category >= 0) {
      d["class"] = category_name(object.category);
      d["score"] = object.objectness;
    }
    d["objectness"] = object.objectness;
    d["zoomed"] = object.zoomed;
    nlohmann::json affordances = nlohmann::json::object();
    for (int a = 0; a < kNumAffordances; ++a)
      affordances[std::string(affordance_keys()[a])] = {{"pixels", object.pixels[a]},
                                                        {"mean_probability", object.mean_probability[a]}};
    d["affordances"] = affordances;
    j["detections"].push_back(d);
  }
  return j;
}

std::vector<train::PredictedObject> objects_from_json(const nlohmann::json& j, const std::string& what) {
  if (!json_format_is(j, "affctx-detections-1"))
    throw std::runtime_error(what + ": not an affctx detections file (format affctx-detections-1)");
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  std::vector<train::PredictedObject> objects;
  try {
    const auto& detections = j.at("detections");
    if (!detections.is_array()) throw std::invalid_argument("\"detections\" must be a list");
    for (size_t i = 0; i < detections.size(); ++i) {
      const auto& d = detections[i];
      const std::string where = "detections[" + std::to_string(i) + "]";
      train::PredictedObject object;
      const auto& box = d.at("box");
      if (!box.is_array() || box.size() != 4) throw std::invalid_argument(where + ".box: expected 4 numbers");
      for (int k = 0; k < 4; ++k)
        object.box[k] = static_cast<float>(json_number_in(box[k], where + ".box", -kFloatMax, kFloatMax));
      const char* score_key = d.contains("objectness") ? "objectness" : "score";
      object.objectness = static_cast<float>(json_number_in(d.at(score_key), where + "." + score_key, 0, 1));
      if (d.contains("class")) {
        const std::string name = d["class"].get<std::string>();
        object.category = datasets::category_index(name);
        if (object.category < 0)
          throw std::invalid_argument(where + ": class \"" + name + "\" is not one of the 17 UMD categories");
      }
      object.zoomed = d.value("zoomed", false);
      for (int a = 0; a < kNumAffordances; ++a) {
        const std::string key(affordance_keys()[a]);
        const auto& entry = d.at("affordances").at(key);
        const std::string at = where + ".affordances." + key;
        object.pixels[a] = static_cast<int>(json_number_in(entry.at("pixels"), at + ".pixels", 0, INT32_MAX));
        object.mean_probability[a] =
            static_cast<float>(json_number_in(entry.at("mean_probability"), at + ".mean_probability", 0, 1));
      }
      objects.push_back(object);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(what + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(what + ": " + e.what());
  }
  return objects;
}

train::Prediction read_prediction(const std::filesystem::path& dir, const cv::Size& frame) {
  const std::filesystem::path json_path = dir / "detections.json", label_path = dir / "label.png";
  if (!std::filesystem::exists(json_path))
    throw std::runtime_error(json_path.string() + ": not found (--inference wants an `affctx infer` folder)");
  const nlohmann::json j = read_json_file(json_path, "the detections");
  train::Prediction prediction;
  prediction.objects = objects_from_json(j, json_path.string());
  prediction.label = datasets::read_image_file(label_path.string(), cv::IMREAD_UNCHANGED, "the label map");
  if (prediction.label.type() != CV_8UC1)
    throw std::runtime_error(label_path.string() + ": not an 8-bit, one-channel label map");
  if (prediction.label.size() != frame)
    throw std::runtime_error(label_path.string() + ": the label map is " + std::to_string(prediction.label.cols) + "x" +
                             std::to_string(prediction.label.rows) + ", the frame " + std::to_string(frame.width) +
                             "x" + std::to_string(frame.height));
  return prediction;
}

cv::Mat render_prediction(const cv::Mat& bgr, const train::Prediction& prediction) {
  cv::Mat out = render_overlay(bgr, prediction.label);
  const double scale = std::max(0.4, out.cols / 640.0);
  for (size_t i = 0; i < prediction.objects.size(); ++i) {
    const Box& b = prediction.objects[i].box;
    const cv::Point p1(static_cast<int>(std::lround(b[0])), static_cast<int>(std::lround(b[1])));
    const cv::Point p2(static_cast<int>(std::lround(b[2])), static_cast<int>(std::lround(b[3])));
    cv::rectangle(out, p1, p2, cv::Scalar(255, 255, 255), 1);
    std::ostringstream text;
    text << "#" << i + 1 << " ";
    if (prediction.objects[i].category >= 0) text << category_name(prediction.objects[i].category) << " ";
    text << std::fixed << std::setprecision(2) << prediction.objects[i].objectness;
    const cv::Point at(p1.x, std::max(static_cast<int>(14 * scale), p1.y - 4));
    cv::putText(out, text.str(), at, cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale, cv::Scalar(0, 0, 0), 3);
    cv::putText(out, text.str(), at, cv::FONT_HERSHEY_SIMPLEX, 0.45 * scale, cv::Scalar(255, 255, 255), 1);
  }
  return out;
}

std::string describe_object(const train::PredictedObject& object, int rank) {
  std::ostringstream line;
  line << "#" << rank << (object.category >= 0 ? " " + category_name(object.category) : std::string()) << " box ["
       << std::lround(object.box[0]) << " " << std::lround(object.box[1]) << " " << std::lround(object.box[2]) << " "
       << std::lround(object.box[3]) << "] " << (object.category >= 0 ? "score " : "objectness ") << std::fixed
       << std::setprecision(3) << object.objectness << ":";
  bool any = false;
  for (int a = 0; a < kNumAffordances; ++a) {
    if (object.pixels[a] == 0) continue;
    line << (any ? ", " : " ") << affordance_names()[a] << " " << object.pixels[a] << " px (p "
         << std::setprecision(2) << object.mean_probability[a] << ")";
    any = true;
  }
  if (!any) line << " no affordance pixels";
  return line.str();
}

void write_prediction(const std::filesystem::path& dir, const train::Prediction& prediction, const cv::Mat& bgr,
                      const PredictionSource& source, bool maps) {
  std::filesystem::create_directories(dir);
  write_file_atomically(dir / "detections.json", prediction_to_json(prediction, source).dump(1) + "\n");
  datasets::write_image_atomically(dir / "label.png", prediction.label);
  datasets::write_image_atomically(dir / "overlay.png", render_prediction(bgr, prediction));
  if (!maps) return;
  for (size_t a = 0; a < prediction.probability.size(); ++a) {
    cv::Mat map16;
    prediction.probability[a].convertTo(map16, CV_16U, 65535.0);
    datasets::write_image_atomically(dir / "maps" / (std::string(affordance_keys()[a]) + ".png"), map16);
  }
}

}  // namespace affctx::eval
