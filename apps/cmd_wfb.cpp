// `affctx wfb --pred P.png --gt G.png`: the weighted F-measure of one pair of 8-bit images, for checking this
// implementation against others. The prediction's value / 255 is the foreground map; the GT's non-zero pixels
// are the object.
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "apps/command.h"
#include "datasets/image_file.h"
#include "eval/wfb.h"

namespace affctx::apps {
namespace {

cv::Mat read_8bit_gray(const std::string& path, const char* what) {
  cv::Mat image = datasets::read_image_file(path, cv::IMREAD_UNCHANGED, what);
  if (image.type() != CV_8UC1) {
    throw std::runtime_error(std::string(what) + " " + path + ": expected an 8-bit single-channel image, got " +
                             std::to_string(image.channels()) + " channel(s) of depth code " +
                             std::to_string(image.depth()));
  }
  return image;
}

struct WfbOptions {
  std::string pred, gt;
};

Registration wfb_command("wfb", "weighted F-measure (Margolin et al. 2014) of one prediction/ground-truth image pair",
                 [](CLI::App& sub) {
                   auto opt = std::make_shared<WfbOptions>();
                   sub.add_option("--pred", opt->pred, "8-bit prediction image; value / 255 is the map")
                       ->required();
                   sub.add_option("--gt", opt->gt, "8-bit ground-truth image; non-zero = object")->required();
                   sub.callback([opt] {
                     const cv::Mat pred = read_8bit_gray(opt->pred, "the prediction");
                     const cv::Mat gt = read_8bit_gray(opt->gt, "the ground truth");
                     if (pred.size() != gt.size()) {
                       throw std::runtime_error("prediction " + opt->pred + " and ground truth " + opt->gt +
                                                " differ in size");
                     }
                     cv::Mat fg(pred.size(), CV_64FC1);
                     for (int y = 0; y < pred.rows; ++y) {
                       for (int x = 0; x < pred.cols; ++x) fg.at<double>(y, x) = pred.at<uint8_t>(y, x) / 255.0;
                     }
                     const std::optional<double> score = eval::weighted_fmeasure(fg, gt != 0);
                     if (!score) {
                       // The reference yields NaN here; say so rather than print a number that looks like a score.
                       std::fprintf(stderr, "affctx wfb: the ground truth %s is empty: no score\n", opt->gt.c_str());
                       std::printf("NaN\n");
                       return;
                     }
                     std::printf("%.10f\n", *score);
                   });
                 });

}  // namespace
}  // namespace affctx::apps
