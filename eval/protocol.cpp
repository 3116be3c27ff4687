#include "eval/protocol.h"

#include "datasets/umd_format.h"

#include <omp.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "eval/wfb.h"

namespace affctx::eval {
namespace {

// Which labels 0..255 occur in a CV_8UC1 map.
std::array<bool, 256> labels_present(const cv::Mat& map) {
  std::array<bool, 256> present{};
  for (int y = 0; y < map.rows; ++y) {
    const uint8_t* row = map.ptr<uint8_t>(y);
    for (int x = 0; x < map.cols; ++x) present[row[x]] = true;
  }
  return present;
}

void require_map(const cv::Mat& map, int type, const cv::Size& size, const std::string& what,
                 const std::string& image_id) {
  const std::string where = image_id.empty() ? std::string() : " of image '" + image_id + "'";
  if (map.empty()) throw std::invalid_argument(what + where + " is empty");
  if (map.type() != type) {
    throw std::invalid_argument(what + where + " has the wrong type (expected " +
                                (type == CV_8UC1 ? std::string("CV_8UC1") : std::string("CV_32FC1")) + ")");
  }
  if (map.size() != size) {
    std::ostringstream msg;
    msg << what << where << " is " << map.cols << "x" << map.rows << ", expected " << size.width << "x"
        << size.height;
    throw std::invalid_argument(msg.str());
  }
}

// ω_r = 2^-r / Σ_{r'=1..R} 2^-r', as wVec in the reference code.
const std::array<double, kNumRanks>& rank_weights() {
  static const std::array<double, kNumRanks> weights = [] {
    std::array<double, kNumRanks> w{};
    double sum = 0.0;
    for (int r = 1; r <= kNumRanks; ++r) sum += w[r - 1] = 1.0 / std::ldexp(1.0, r);
    for (double& v : w) v /= sum;
    return w;
  }();
  return weights;
}

ProtocolTable mean_table(const std::vector<AffordanceScores>& per_image) {
  ProtocolTable table;
  double sum_over_affordances = 0.0;
  int affordances_scored = 0;
  for (int a = 0; a < kNumAffordances; ++a) {
    double sum = 0.0;
    int count = 0;
    for (const auto& scores : per_image) {
      if (scores[a]) {
        sum += *scores[a];
        ++count;
      }
    }
    table.image_counts[a] = count;
    if (count > 0) {
      table.per_affordance[a] = sum / count;
      sum_over_affordances += sum / count;
      ++affordances_scored;
    }
  }
  if (affordances_scored > 0) table.average = sum_over_affordances / affordances_scored;
  return table;
}

}  // namespace

const std::array<std::string_view, kNumAffordances>& affordance_names() {
  // Views of the dataset vocabulary (datasets/umd_format.h), without its background entry.
  static const std::array<std::string_view, kNumAffordances> names = [] {
    std::array<std::string_view, kNumAffordances> n;
    for (int a = 1; a <= kNumAffordances; ++a) n[a - 1] = affctx::affordance_names()[a];
    return n;
  }();
  return names;
}

const std::array<std::string_view, kNumAffordances>& affordance_keys() {
  static const std::array<std::string_view, kNumAffordances> keys = [] {
    std::array<std::string_view, kNumAffordances> k;
    for (int a = 1; a <= kNumAffordances; ++a) k[a - 1] = affctx::affordance_keys()[a];
    return k;
  }();
  return keys;
}

AffordanceScores score_affordances(const cv::Mat& pred_label, const cv::Mat& gt_label) {
  require_map(gt_label, CV_8UC1, gt_label.size(), "ground-truth label map", "");
  require_map(pred_label, CV_8UC1, gt_label.size(), "predicted label map", "");
  const auto present = labels_present(gt_label);
  AffordanceScores scores;
  cv::Mat pred_mask, gt_mask;
  for (int a = 1; a <= kNumAffordances; ++a) {
    if (!present[a]) continue;
    cv::compare(pred_label, a, pred_mask, cv::CMP_EQ);
    cv::compare(gt_label, a, gt_mask, cv::CMP_EQ);
    scores[a - 1] = weighted_fmeasure(pred_mask, gt_mask);
  }
  return scores;
}

AffordanceScores score_ranked(const std::vector<cv::Mat>& prob, const std::vector<cv::Mat>& gt_rank) {
  if (prob.size() != kNumAffordances || gt_rank.size() != kNumAffordances) {
    throw std::invalid_argument("score_ranked: expected 7 probability maps and 7 rank maps, got " +
                                std::to_string(prob.size()) + " and " + std::to_string(gt_rank.size()));
  }
  const auto& weights = rank_weights();
  AffordanceScores scores;
  cv::Mat rank_mask;
  for (int a = 1; a <= kNumAffordances; ++a) {
    const std::string name(affordance_names()[a - 1]);
    require_map(gt_rank[a - 1], CV_8UC1, gt_rank[0].size(), "rank map of " + name, "");
    require_map(prob[a - 1], CV_32FC1, gt_rank[0].size(), "probability map of " + name, "");
    const auto present = labels_present(gt_rank[a - 1]);
    bool any_rank = false;
    double ranked = 0.0;
    for (int r = 1; r <= kNumRanks; ++r) {
      if (!present[r]) continue;  // an absent rank adds 0; the weights are not renormalised
      any_rank = true;
      cv::compare(gt_rank[a - 1], r, rank_mask, cv::CMP_EQ);
      ranked += weights[r - 1] * *weighted_fmeasure(prob[a - 1], rank_mask);
    }
    if (any_rank) scores[a - 1] = ranked;
  }
  return scores;
}

ProtocolTable summarise_fmeasure(const std::vector<ImageScores>& images, bool legacy_umd_averaging) {
  std::vector<AffordanceScores> per_image;
  per_image.reserve(images.size());
  for (const auto& image : images) per_image.push_back(image.fmeasure);
  if (legacy_umd_averaging) {
    // F_wb_aff = nan(N, 1) once, before the affordance loop: carry each image's last score forward.
    std::vector<AffordanceScores> carried(per_image.size());
    for (size_t i = 0; i < per_image.size(); ++i) {
      std::optional<double> last;
      for (int a = 0; a < kNumAffordances; ++a) {
        if (per_image[i][a]) last = per_image[i][a];
        carried[i][a] = last;
      }
    }
    per_image = std::move(carried);
  }
  return mean_table(per_image);
}

ProtocolTable summarise_ranked(const std::vector<ImageScores>& images) {
  std::vector<AffordanceScores> per_image;
  per_image.reserve(images.size());
  for (const auto& image : images) per_image.push_back(image.ranked);
  return mean_table(per_image);
}

ProtocolAccumulator::ProtocolAccumulator(int threads, int batch_size)
    : threads_(threads > 0 ? threads : omp_get_max_threads()),
      batch_size_(batch_size > 0 ? static_cast<size_t>(batch_size) : static_cast<size_t>(4 * threads_)) {}

void ProtocolAccumulator::add_image(EvalImage image) {
  require_map(image.gt_label, CV_8UC1, image.gt_label.size(), "ground-truth label map", image.id);
  require_map(image.pred_label, CV_8UC1, image.gt_label.size(), "predicted label map", image.id);
  if (image.prob.empty() != image.gt_rank.empty()) {
    throw std::invalid_argument("image '" + image.id + "': probability maps and rank maps come together");
  }
  if (!image.prob.empty()) {
    if (image.prob.size() != kNumAffordances || image.gt_rank.size() != kNumAffordances) {
      throw std::invalid_argument("image '" + image.id + "': expected 7 probability maps and 7 rank maps");
    }
    for (int a = 0; a < kNumAffordances; ++a) {
      const std::string name(affordance_names()[a]);
      require_map(image.prob[a], CV_32FC1, image.gt_label.size(), "probability map of " + name, image.id);
      require_map(image.gt_rank[a], CV_8UC1, image.gt_label.size(), "rank map of " + name, image.id);
    }
  }
  pending_.push_back(std::move(image));
  if (pending_.size() >= batch_size_) score_pending();
}

void ProtocolAccumulator::score_pending() {
  const size_t first = scores_.size();
  scores_.resize(first + pending_.size());
  const int n = static_cast<int>(pending_.size());
  // Each image writes only its own slot and WFb is deterministic, so any thread count gives the same bits.
  // Exceptions may not leave an OpenMP region: keep the first message and rethrow after the loop.
  std::string error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_)
  for (int i = 0; i < n; ++i) {
    try {
      ImageScores& out = scores_[first + i];
      const EvalImage& image = pending_[i];
      out.id = image.id;
      out.fmeasure = score_affordances(image.pred_label, image.gt_label);
      if (!image.prob.empty()) out.ranked = score_ranked(image.prob, image.gt_rank);
    } catch (const std::exception& e) {
#pragma omp critical(affctx_eval_protocol_error)
      if (error.empty()) error = "image '" + pending_[i].id + "': " + e.what();
    }
  }
  pending_.clear();
  if (!error.empty()) throw std::runtime_error(error);
}

const std::vector<ImageScores>& ProtocolAccumulator::finish() {
  if (!pending_.empty()) score_pending();
  return scores_;
}

}  // namespace affctx::eval
