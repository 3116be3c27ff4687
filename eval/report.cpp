#include "eval/report.h"

#include "core/atomic_file.h"
#include "datasets/label_overlay.h"
#include "datasets/provenance.h"
#include "datasets/umd_format.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace affctx::eval {
namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json table_to_json(const ProtocolTable& table) {
  nlohmann::json out = nlohmann::json::object();
  for (int a = 0; a < kNumAffordances; ++a) {
    const std::string key(affordance_keys()[a]);
    out[key] = table.per_affordance[a] ? nlohmann::json(*table.per_affordance[a]) : nlohmann::json(nullptr);
  }
  out["average"] = table.average ? nlohmann::json(*table.average) : nlohmann::json(nullptr);
  return out;
}

nlohmann::json counts_to_json(const ProtocolTable& table) {
  nlohmann::json out = nlohmann::json::object();
  for (int a = 0; a < kNumAffordances; ++a) out[std::string(affordance_keys()[a])] = table.image_counts[a];
  return out;
}

std::string format_score(const std::optional<double>& v, int decimals) {
  if (!v) return "–";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << *v;
  return s.str();
}

std::string markdown_table(const std::string& title, const ProtocolTable& table) {
  std::ostringstream md;
  md << "## " << title << "\n\n|";
  for (const auto& name : affordance_names()) md << " " << name << " |";
  md << " average |\n|";
  for (int a = 0; a <= kNumAffordances; ++a) md << "---:|";
  md << "\n|";
  for (int a = 0; a < kNumAffordances; ++a) md << " " << format_score(table.per_affordance[a], 4) << " |";
  md << " " << format_score(table.average, 4) << " |\n|";
  for (int a = 0; a < kNumAffordances; ++a) md << " " << table.image_counts[a] << " img |";
  md << " |\n\n";
  return md.str();
}

// A panel's caption at its top left, white on a dark outline so that it reads on light images too; sized to the
// panel (about 11 pixels high on a 320-pixel panel).
void draw_caption(cv::Mat& panel, const std::string& text) {
  const double font_scale = std::max(0.35, 0.5 * panel.cols / 320.0);
  const cv::Point at(6, static_cast<int>(6 + 22 * font_scale));
  cv::putText(panel, text, at, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(panel, text, at, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

std::string image_file_name(const std::string& id) {
  std::string out = id.empty() ? std::string("image") : id;
  for (char& c : out) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  return out;
}

const std::array<cv::Vec3b, kNumAffordances + 1>& affordance_colours_bgr() {
  static const std::array<cv::Vec3b, kNumAffordances + 1> colours = [] {
    std::array<cv::Vec3b, kNumAffordances + 1> bgr;
    for (size_t id = 0; id < bgr.size(); ++id) {
      const Rgb& c = affctx::affordance_colours_rgb()[id];
      bgr[id] = cv::Vec3b(c[2], c[1], c[0]);
    }
    return bgr;
  }();
  return colours;
}

cv::Mat render_overlay(const cv::Mat& bgr, const cv::Mat& label) { return datasets::render_label_overlay(bgr, label); }

cv::Mat render_comparison(const cv::Mat& bgr, const cv::Mat& pred_label, const cv::Mat& gt_label) {
  cv::Mat pred = render_overlay(bgr, pred_label), gt = render_overlay(bgr, gt_label);
  const double scale = std::max(0.4, pred.cols / 640.0);
  cv::putText(pred, "prediction", {8, static_cast<int>(24 * scale)}, cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale,
              cv::Scalar(255, 255, 255), 2);
  cv::putText(gt, "ground truth", {8, static_cast<int>(24 * scale)}, cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale,
              cv::Scalar(255, 255, 255), 2);
  cv::Mat both;
  cv::hconcat(pred, gt, both);
  return both;
}

cv::Mat render_strip(const cv::Mat& bgr, const cv::Mat& pred_label, const cv::Mat& gt_label, int max_width) {
  if (pred_label.size() != gt_label.size())
    throw std::invalid_argument("render_strip: the predicted and ground-truth label maps differ in size");
  std::vector<cv::Mat> panels = {
      bgr.empty() ? cv::Mat(gt_label.size(), CV_8UC3, cv::Scalar(128, 128, 128)) : bgr.clone(),
      render_overlay(bgr, pred_label), render_overlay(bgr, gt_label)};
  const int panel_width = std::min(gt_label.cols, std::max(1, max_width / 3));
  const char* captions[] = {"input", "prediction", "ground truth"};
  for (size_t p = 0; p < panels.size(); ++p) {
    if (panel_width < panels[p].cols) {
      // Area averaging: the shrunk overlay keeps its colours inside the labelled regions.
      const int height = std::max(1, (panels[p].rows * panel_width + panels[p].cols / 2) / panels[p].cols);
      cv::resize(panels[p], panels[p], {panel_width, height}, 0, 0, cv::INTER_AREA);
    }
    draw_caption(panels[p], captions[p]);
  }
  cv::Mat strip;
  cv::hconcat(panels, strip);
  return strip;
}

nlohmann::json scores_to_json(const RunInfo& info, size_t images, const ProtocolTable& fmeasure,
                              const std::optional<ProtocolTable>& ranked, bool legacy_umd_averaging) {
  nlohmann::json j;
  j["format"] = "affctx-eval-1";
  j["method"] = info.method;
  j["variant"] = info.variant;
  j["data"] = {{"kind", info.data_kind}, {"split", info.split}, {"side", info.side}};
  j["images"] = images;
  j["legacy_umd_averaging"] = legacy_umd_averaging;
  j["fmeasure"] = table_to_json(fmeasure);
  j["fmeasure_images"] = counts_to_json(fmeasure);
  if (ranked) {
    j["ranked"] = table_to_json(*ranked);
    j["ranked_images"] = counts_to_json(*ranked);
  }
  return j;
}

EvalReport::EvalReport(std::filesystem::path run_dir, RunInfo info, ReportOptions options)
    : run_dir_(std::move(run_dir)),
      info_(std::move(info)),
      options_(options),
      accumulator_(options.threads, options.batch_size) {
  if (!datasets::is_data_kind(info_.data_kind)) {
    throw std::invalid_argument("EvalReport: data kind must be \"synthetic\", \"umd\" or \"umd_format\", got \"" + info_.data_kind +
                                "\"");
  }
  if (info_.side != "test" && info_.side != "train") {
    throw std::invalid_argument("EvalReport: side must be \"test\" or \"train\", got \"" + info_.side + "\"");
  }
}

void EvalReport::add_image(EvalImage image, const cv::Mat& bgr) {
  if (finished_) throw std::logic_error("EvalReport::add_image after finish");
  const bool overlay = options_.overlay_every > 0 && images_added_ % options_.overlay_every == 0 &&
                       overlays_written_ < options_.overlay_limit;
  ++images_added_;
  if (overlay && !image.pred_label.empty() && image.pred_label.size() == image.gt_label.size()) {
    std::vector<uint8_t> png;
    cv::imencode(".png", render_comparison(bgr, image.pred_label, image.gt_label), png);
    write_file_atomically(eval_dir() / "overlays" / (image_file_name(image.id) + ".png"),
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    ++overlays_written_;
  }
  const auto start = Clock::now();
  accumulator_.add_image(std::move(image));
  scoring_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
}

nlohmann::json EvalReport::finish(const nlohmann::json& extra) {
  if (finished_) throw std::logic_error("EvalReport::finish called twice");
  finished_ = true;
  const auto start = Clock::now();
  const std::vector<ImageScores>& scores = accumulator_.finish();
  const ProtocolTable fmeasure = summarise_fmeasure(scores, options_.legacy_umd_averaging);
  std::optional<ProtocolTable> ranked;
  const bool any_ranked = std::any_of(scores.begin(), scores.end(), [](const ImageScores& s) {
    return std::any_of(s.ranked.begin(), s.ranked.end(), [](const auto& r) { return r.has_value(); });
  });
  if (any_ranked) ranked = summarise_ranked(scores);
  scoring_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();

  nlohmann::json j = scores_to_json(info_, scores.size(), fmeasure, ranked, options_.legacy_umd_averaging);
  j["timing"] = {{"scoring_seconds", scoring_seconds_}};
  j.merge_patch(extra);

  std::ostringstream csv;
  csv << "image";
  for (const char* protocol : {"fmeasure_", "ranked_"}) {
    for (const auto& key : affordance_keys()) csv << "," << protocol << key;
  }
  csv << "\n" << std::setprecision(17);
  for (const auto& s : scores) {
    csv << s.id;
    for (const AffordanceScores* row : {&s.fmeasure, &s.ranked}) {
      for (const auto& v : *row) {
        csv << ",";
        if (v) csv << *v;
      }
    }
    csv << "\n";
  }

  std::ostringstream md;
  md << "# Evaluation of " << info_.method << "\n\n"
     << "Data: " << datasets::data_kind_words(info_.data_kind) << ", " << info_.split << " split, "
     << info_.side << " side, " << scores.size() << " images."
     << (options_.legacy_umd_averaging ? " Averaging: legacy UMD script (stale scores enter the means)." : "")
     << "\n\n"
     << markdown_table("Weighted F-measure", fmeasure);
  if (ranked) md << markdown_table("Ranked weighted F-measure", *ranked);
  md << "Scoring took " << std::fixed << std::setprecision(2) << scoring_seconds_ << " s.\n";

  write_file_atomically(eval_dir() / "per_image.csv", csv.str());
  write_file_atomically(eval_dir() / "scores.md", md.str());
  write_file_atomically(eval_dir() / "scores.json", j.dump(2) + "\n");
  return j;
}

}  // namespace affctx::eval
