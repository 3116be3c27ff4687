#include "eval/detection_accuracy.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "layers/boxes.h"

namespace affctx::eval {
namespace {

double fraction(int part, int whole) {
  return whole > 0 ? static_cast<double>(part) / whole : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json fraction_json(double value) {
  return std::isnan(value) ? nlohmann::json(nullptr) : nlohmann::json(value);
}

nlohmann::json counts_json(const DetectionCounts& c) {
  return {{"objects", c.objects},
          {"detected", c.detected},
          {"recall", fraction_json(c.recall())},
          {"correct", c.correct},
          {"accuracy", fraction_json(c.accuracy())},
          {"frames", c.frames},
          {"frames_top_correct", c.frames_top_correct},
          {"frame_accuracy", fraction_json(c.frame_accuracy())}};
}

std::string fraction_text(double value, int precision) {
  if (std::isnan(value)) return "";
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << value;
  return out.str();
}

}  // namespace

double DetectionCounts::recall() const { return fraction(detected, objects); }
double DetectionCounts::accuracy() const { return fraction(correct, objects); }
double DetectionCounts::frame_accuracy() const { return fraction(frames_top_correct, frames); }

DetectionCounts& DetectionCounts::operator+=(const DetectionCounts& other) {
  objects += other.objects;
  detected += other.detected;
  correct += other.correct;
  frames += other.frames;
  frames_top_correct += other.frames_top_correct;
  return *this;
}

DetectionAccuracy::DetectionAccuracy(float iou_threshold)
    : iou_threshold_(iou_threshold), per_category_(datasets::umd_categories().size()) {}

void DetectionAccuracy::add_frame(const Box& gt_box, int gt_category,
                                  const std::vector<train::PredictedObject>& detections) {
  if (gt_category < 0 || static_cast<size_t>(gt_category) >= per_category_.size())
    throw std::invalid_argument("DetectionAccuracy: category " + std::to_string(gt_category) + " is not one of the " +
                                std::to_string(per_category_.size()) + " UMD categories");
  DetectionCounts& counts = per_category_[gt_category];
  ++counts.objects;
  ++counts.frames;
  const train::PredictedObject* best_overlapping = nullptr;
  const train::PredictedObject* top = nullptr;
  for (const train::PredictedObject& d : detections) {
    if (!top || d.objectness > top->objectness) top = &d;
    if (box_iou(d.box, gt_box) >= iou_threshold_ &&
        (!best_overlapping || d.objectness > best_overlapping->objectness))
      best_overlapping = &d;
  }
  if (best_overlapping) {
    ++counts.detected;
    if (best_overlapping->category == gt_category) ++counts.correct;
  }
  if (top && top->category == gt_category) ++counts.frames_top_correct;
}

DetectionCounts DetectionAccuracy::overall() const {
  DetectionCounts total;
  for (const DetectionCounts& c : per_category_) total += c;
  return total;
}

nlohmann::json DetectionAccuracy::to_json() const {
  nlohmann::json per_category = nlohmann::json::object();
  for (size_t k = 0; k < per_category_.size(); ++k)
    if (per_category_[k].objects > 0) per_category[datasets::umd_categories()[k].name] = counts_json(per_category_[k]);
  return {{"iou_threshold", iou_threshold_}, {"overall", counts_json(overall())}, {"per_category", per_category}};
}

std::string DetectionAccuracy::to_csv() const {
  std::ostringstream out;
  out << "category,objects,detected,recall,correct,accuracy,frames,frames_top_correct,frame_accuracy\n";
  const auto row = [&out](const std::string& name, const DetectionCounts& c) {
    out << name << "," << c.objects << "," << c.detected << "," << fraction_text(c.recall(), 6) << "," << c.correct
        << "," << fraction_text(c.accuracy(), 6) << "," << c.frames << "," << c.frames_top_correct << ","
        << fraction_text(c.frame_accuracy(), 6) << "\n";
  };
  for (size_t k = 0; k < per_category_.size(); ++k)
    if (per_category_[k].objects > 0) row(datasets::umd_categories()[k].name, per_category_[k]);
  row("overall", overall());
  return out.str();
}

std::string DetectionAccuracy::table() const {
  std::ostringstream out;
  out << std::left << std::setw(12) << "category" << std::right << std::setw(8) << "objects" << std::setw(9)
      << "recall" << std::setw(10) << "accuracy" << std::setw(13) << "top-1 frame" << "\n";
  const auto row = [&out](const std::string& name, const DetectionCounts& c) {
    out << std::left << std::setw(12) << name << std::right << std::setw(8) << c.objects << std::setw(9)
        << fraction_text(c.recall(), 3) << std::setw(10) << fraction_text(c.accuracy(), 3) << std::setw(13)
        << fraction_text(c.frame_accuracy(), 3) << "\n";
  };
  for (size_t k = 0; k < per_category_.size(); ++k)
    if (per_category_[k].objects > 0) row(datasets::umd_categories()[k].name, per_category_[k]);
  row("overall", overall());
  return out.str();
}

void DetectionAccuracy::write_csv(const std::filesystem::path& dir) const {
  write_file_atomically(dir / "detection_accuracy.csv", to_csv());
}

}  // namespace affctx::eval
