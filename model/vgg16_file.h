// ImageNet VGG-16 weight files as the three places users get them from write them, read into one form: Caffe's
// layouts and Caffe's input convention, which is ours (BGR order with depth in the blue slot, channel 0;
// mean-subtracted 0..255 units; datasets/preprocess.h):
//   conv{s}_{k}: weight [out, in, kh, kw], bias [out]; conv1_1's input channel 0 is blue (our depth), 1 green, 2 red
//   fc6, fc7, fc8: weight [out, in], bias [out]; fc6's inputs in (c, h, w) order of the 7x7 pool5 grid
// The readers (one file each):
//   vgg16_caffe.cpp:       .caffemodel, a caffe.NetParameter (model/proto/caffe_weights.proto), old `layers` or new
//                          `layer` list; blobs as they are (this is the layout and convention above).
//   vgg16_keras.cpp:       Keras HDF5 (with or without the top), names from the layer_names / weight_names
//                          attributes; kernels (kh, kw, in, out) -> (out, in, kh, kw), fc1's (h, w, c) rows -> (c, h, w).
//                          Its input convention is already Caffe's (the weights were converted from Caffe).
//   vgg16_torchvision.cpp: the HDF5 file scripts/convert_torchvision_vgg16.py writes from a torchvision state dict
//                          (the tensors under their state-dict names); conv1_1 is converted from torchvision's RGB
//                          [0, 1] mean/std input to ours (torchvision_conv1_1_to_caffe).
// Every reader throws std::runtime_error naming the file for a file it cannot read or that is not VGG-16 shaped
// (a conv whose weight is not 4-D, a layer without its bias).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "autograd/tensor.h"

namespace affctx::train {

enum class PretrainedFormat { kAuto, kCaffe, kKeras, kTorchvision, kAffctx };
// "auto" | "caffe" | "keras" | "torchvision" | "affctx"; throws std::invalid_argument listing the choices.
PretrainedFormat parse_pretrained_format(const std::string& text);
std::string pretrained_format_name(PretrainedFormat format);
// The format of an existing file from its contents: not HDF5 -> caffe; HDF5 with a root attribute layer_names ->
// keras, with affctx_source = torchvision_vgg16 -> torchvision, with format_version -> affctx (a weights file).
// Throws std::runtime_error for an HDF5 file that is none of these.
PretrainedFormat detect_pretrained_format(const std::filesystem::path& path);

struct Vgg16Layer {
  Tensor weight, bias;                  // Caffe layout (above)
  std::vector<std::string> file_names;  // the file's tensors it came from, e.g. "block1_conv1/block1_conv1_W_1:0"
};

struct Vgg16File {
  PretrainedFormat format = PretrainedFormat::kCaffe;
  std::filesystem::path path;
  std::map<std::string, Vgg16Layer> layers;  // by Caffe name: conv1_1 ... conv5_3, fc6, fc7, fc8 (those present)
  std::vector<std::string> tensors;          // every parameter tensor of the file, by the file's own name
  std::vector<std::string> notes;            // conversions applied, for the import report
};

// The 13 convs in order: conv1_1, conv1_2, conv2_1, ..., conv5_3.
const std::vector<std::string>& vgg16_conv_names();

Vgg16File read_caffe_vgg16(const std::filesystem::path& path);
Vgg16File read_keras_vgg16(const std::filesystem::path& path);

// torchvision's input convention: RGB in [0, 1], normalised per channel by these (transforms.Normalize).
inline constexpr std::array<double, 3> kTorchvisionMean{0.485, 0.456, 0.406};
inline constexpr std::array<double, 3> kTorchvisionStd{0.229, 0.224, 0.225};

// `input_mean`: the means our preprocessing subtracts from channels (depth/blue, green, red), 0..255 units.
Vgg16File read_torchvision_vgg16(const std::filesystem::path& path, const std::array<double, 3>& input_mean);

// torchvision's conv1_1 (weight [out, 3, kh, kw] over R, G, B in torchvision's normalised units; bias [out]) as a
// conv over our input x_c = p_c - input_mean_c (p: 0..255 pixel in B, G, R order): input channels reversed
// (R, G, B -> B, G, R), each divided by 255 * std of its colour, and sum_{c,kh,kw} w * (input_mean_c / 255 -
// mean_c) / std_c added to the bias. Exact wherever the kernel does not reach the zero padding (zero in our units
// is not zero in torchvision's). Computed in double.
void torchvision_conv1_1_to_caffe(const Tensor& weight_rgb, const Tensor& bias, const std::array<double, 3>& input_mean,
                                  Tensor* weight_bgr, Tensor* bias_bgr);

}  // namespace affctx::train
