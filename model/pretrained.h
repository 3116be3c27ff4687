// Starting AffContext from ImageNet VGG-16 weights: a file of one of the formats of model/vgg16_file.h (or an affctx
// weights file that `affctx weights import` wrote) copied into a network's parameters by an explicit table:
//   conv{s}_{k}  -> backbone.conv{s}_{k}.weight / .bias   (all 13; a shape mismatch is refused)
//   fc6, fc7     -> detection.fc6 / detection.fc7          (when the shapes agree: fc_dim 4096, 512 x 7 x 7 inputs;
//                                                          otherwise they keep their initialisation, reported)
//   fc8          -> unused (ImageNet's 1000 classes)
// Refused, each with the key to change: model.input_std other than 1 (the weights expect raw 0..255 units, and
// the backbone would divide the input first); backbone shapes that differ from the file's (model.backbone_width).
// The report says which of our parameters were filled (and from which of the file's tensors), which kept their
// initialisation, and which of the file's tensors were not used.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "layers/affcontext_config.h"
#include "layers/module.h"
#include "model/vgg16_file.h"

namespace affctx::train {

// A combination that cannot be right (what() says what to change) or a file that is not VGG-16.
class PretrainedError : public std::runtime_error {
 public:
  explicit PretrainedError(const std::string& what) : std::runtime_error(what) {}
};

struct ImportReport {
  std::filesystem::path source;
  PretrainedFormat format = PretrainedFormat::kCaffe;
  std::vector<std::pair<std::string, std::string>> filled;  // our parameter <- the file's tensor
  std::vector<std::pair<std::string, std::string>> kept;    // our parameter, why it kept its initialisation
  std::vector<std::string> unused;                          // the file's tensors no parameter took
  std::vector<std::string> notes;                           // conversions applied, conventions to know about

  std::vector<std::string> filled_names() const;
  // The whole report, one section per list.
  std::string text() const;
  // One line: "imported 30 of 64 parameters from F (caffe); 34 kept their initialisation; 2 file tensors unused".
  std::string summary() const;
};

// The means our preprocessing subtracts from channels (depth, green, red) (datasets/preprocess.h).
std::array<double, 3> input_means();

// Reads `file` (format detected when kAuto) and copies it into `params`, the parameters of an AffContext built
// from `config`, in place. Throws PretrainedError for the refusals above, std::runtime_error for unreadable files.
ImportReport import_pretrained(const std::filesystem::path& file, const AffContextConfig& config,
                               const std::vector<NamedParameter>& params,
                               PretrainedFormat format = PretrainedFormat::kAuto);

}  // namespace affctx::train
