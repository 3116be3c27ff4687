#include "trials/target_check.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <memory>
#include <numeric>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "core/statistics.h"
#include "trials/scene_truth.h"
#include "core/json_file.h"
#include "synth/synth_3d.h"
#include "datasets/umd_dataset.h"
#include "core/progress.h"

namespace affctx::arm {

double ErrorStats::median() const { return quantile(0.5); }

double ErrorStats::mean() const {
  if (errors_mm.empty()) return std::nan("");
  return std::accumulate(errors_mm.begin(), errors_mm.end(), 0.0) / static_cast<double>(errors_mm.size());
}

double ErrorStats::quantile(double q) const { return affctx::quantile(errors_mm, q); }

double ErrorStats::fraction_within(double mm) const {
  if (errors_mm.empty()) return std::nan("");
  return static_cast<double>(std::count_if(errors_mm.begin(), errors_mm.end(), [&](double e) { return e <= mm; })) /
         static_cast<double>(errors_mm.size());
}

namespace {

const char* kTasks[] = {"grasp", "contain", "support"};

int task_affordance(const std::string& task) {
  return task == "grasp" ? kGrasp : task == "contain" ? kContain : kSupport;
}

// The error of a computed target against the parts of its affordance (see the header), metres.
double target_error(const std::string& task, const ActOutcome& outcome, const std::vector<const TruePart*>& parts,
                    const ActConfig& config) {
  double best = std::numeric_limits<double>::infinity();
  for (const TruePart* part : parts) {
    double e = 0;
    if (task == "grasp") {
      e = std::max(0.0, part->distance(outcome.grasp->position));
    } else if (task == "contain") {
      const Eigen::Vector3d d = outcome.place->position - part->centre();
      e = std::hypot(d.x(), d.y());
    } else {
      const Eigen::Vector3d surface =
          outcome.place->position - config.act.targets.place_clearance_m * Eigen::Vector3d::UnitZ();
      e = std::max(0.0, part->distance(surface));
    }
    best = std::min(best, e);
  }
  return best;
}

std::string failure_key(const ActOutcome& outcome) {
  if (outcome.stage == "perception") return "perception (no detection with the affordance)";
  const auto status_of = [](const auto& target) { return std::string(status_name(target->status)); };
  if (outcome.grasp && !outcome.grasp->ok()) return "geometry: " + status_of(outcome.grasp);
  if (outcome.place && !outcome.place->ok()) return "geometry: " + status_of(outcome.place);
  return outcome.stage + ": " + outcome.message;
}

}  // namespace

TargetCheckReport check_targets(const train::Predictor& predictor, const ActConfig& config,
                                const TargetCheckOptions& options) {
  datasets::DatasetOptions data_options = predictor.experiment().data;
  data_options.flip = false;
  data_options.object_zoom = 0;
  data_options.cache_dir.clear();
  data_options.side = datasets::parse_side(options.side);
  const datasets::UmdDataset data(data_options);
  const size_t count = options.limit > 0 ? std::min<size_t>(data.size(), static_cast<size_t>(options.limit)) : data.size();
  if (count == 0) throw std::runtime_error("targets: the " + options.side + " side has no frames (" + data.root() + ")");
  std::unique_ptr<Progress> progress;
  if (options.log) {
    ProgressOptions p;
    p.total_iterations = static_cast<int64_t>(count);
    p.log_every = 50;
    progress = std::make_unique<Progress>(*options.log, p);
  }
  TargetCheckReport report;
  for (const char* task : kTasks) report.by_task[task];
  for (size_t i = 0; i < count; ++i) {
    const datasets::FrameRecord& record = data.frame(i);
    const datasets::FramePaths paths = datasets::frame_paths(data.root(), record.tool, record.frame);
    const std::string scene_path = datasets::scene_json_path(paths);
    if (!std::filesystem::exists(scene_path))
      throw std::runtime_error(scene_path + ": no scene JSON (targets needs a rendered dataset: affctx synth writes one "
                               "per frame)");
    const nlohmann::json scene = read_json_file(scene_path, "the scene");
    const Camera camera = camera_from_scene(scene, config.act.world_from_base);
    const std::vector<TruePart> parts = true_parts(scene, config.act.world_from_base);
    const datasets::RawFrame raw = datasets::read_raw_frame(paths, data_options.expected_width, data_options.expected_height);
    const train::Prediction prediction = predictor.predict(raw.bgr, raw.depth, paths.rgb);
    std::map<int, ObjectGeometry> geometry;  // the frame's detections' geometry, shared by the three tasks
    for (const char* task : kTasks) {
      std::vector<const TruePart*> matching;
      for (const TruePart& part : parts)
        if (part.affordance == task_affordance(task)) matching.push_back(&part);
      if (matching.empty()) continue;
      ErrorStats& stats = report.by_task[task];
      ++stats.frames;
      ActRequest request;
      request.task = parse_task(task);
      const ActOutcome outcome = perceive(prediction, raw.depth, camera, request, config, &geometry);
      if (!outcome.ok) {
        ++stats.failures[failure_key(outcome)];
        continue;
      }
      stats.errors_mm.push_back(1000.0 * target_error(task, outcome, matching, config));
    }
    ++report.frames;
    if (progress) progress->update(static_cast<int64_t>(i + 1), {}, std::nan(""), prediction.seconds);
  }
  if (progress) progress->finish();
  return report;
}

nlohmann::json TargetCheckReport::to_json() const {
  nlohmann::json j;
  j["format"] = "affctx-targets-1";
  j["frames"] = frames;
  for (const auto& [task, s] : by_task) {
    nlohmann::json t = {{"frames", s.frames}, {"targets", s.errors_mm.size()}, {"failures", s.failures}};
    if (!s.errors_mm.empty()) {
      t["median_mm"] = s.median();
      t["mean_mm"] = s.mean();
      t["p90_mm"] = s.quantile(0.9);
      t["within_10mm"] = s.fraction_within(10);
      t["within_20mm"] = s.fraction_within(20);
    }
    j["tasks"][task] = t;
  }
  return j;
}

std::string TargetCheckReport::table() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  out << "| target | frames with the part | targets computed | median (mm) | mean (mm) | 90th pct (mm) | within 10 mm "
         "| within 20 mm | no target: why |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const char* task : kTasks) {
    const ErrorStats& s = by_task.at(task);
    out << "| " << task << " | " << s.frames << " | " << s.errors_mm.size() << " | ";
    if (s.errors_mm.empty()) {
      out << "- | - | - | - | - | ";
    } else {
      out << s.median() << " | " << s.mean() << " | " << s.quantile(0.9) << " | " << 100 * s.fraction_within(10)
          << "% | " << 100 * s.fraction_within(20) << "% | ";
    }
    std::string why;
    for (const auto& [reason, n] : s.failures) why += (why.empty() ? "" : "; ") + reason + " " + std::to_string(n);
    out << (why.empty() ? "-" : why) << " |\n";
  }
  return out.str();
}

}  // namespace affctx::arm
