// VGG-16 from a torchvision state dict, as scripts/convert_torchvision_vgg16.py writes it to HDF5 (model/vgg16_file.h):
// one float32 dataset per state-dict entry under its own name ("features.0.weight"), root attribute
// affctx_source = "torchvision_vgg16". torchvision's layouts are Caffe's ((out, in, kh, kw); fc (out, in) with
// classifier.0's inputs in (c, h, w) order, as torch.flatten of [N, 512, 7, 7] gives them); only the input
// convention differs, and only conv1_1 sees the input.
#include <cstdio>
#include <stdexcept>

#include "model/vgg16_file.h"
#include "model/weights_io.h"

namespace affctx::train {
namespace {

// The explicit table: state-dict prefix -> Caffe layer.
const std::vector<std::pair<std::string, std::string>>& torchvision_table() {
  static const std::vector<std::pair<std::string, std::string>> table{
      {"features.0", "conv1_1"},  {"features.2", "conv1_2"},  {"features.5", "conv2_1"},  {"features.7", "conv2_2"},
      {"features.10", "conv3_1"}, {"features.12", "conv3_2"}, {"features.14", "conv3_3"}, {"features.17", "conv4_1"},
      {"features.19", "conv4_2"}, {"features.21", "conv4_3"}, {"features.24", "conv5_1"}, {"features.26", "conv5_2"},
      {"features.28", "conv5_3"}, {"classifier.0", "fc6"},    {"classifier.3", "fc7"},    {"classifier.6", "fc8"}};
  return table;
}

}  // namespace

void torchvision_conv1_1_to_caffe(const Tensor& weight_rgb, const Tensor& bias, const std::array<double, 3>& input_mean,
                                  Tensor* weight_bgr, Tensor* bias_bgr) {
  if (weight_rgb.dim() != 4 || weight_rgb.size(1) != 3 || bias.dim() != 1 || bias.size(0) != weight_rgb.size(0))
    throw std::invalid_argument("torchvision conv1_1: expected weight [out, 3, kh, kw] and bias [out], got " +
                                shape_str(weight_rgb.shape()) + " and " + shape_str(bias.shape()));
  const int64_t c_out = weight_rgb.size(0), taps = weight_rgb.size(2) * weight_rgb.size(3);
  Tensor w(weight_rgb.shape());
  Tensor b({c_out});
  for (int64_t o = 0; o < c_out; ++o) {
    double folded = bias.data()[o];
    for (int c = 0; c < 3; ++c) {       // our channel c: 0 blue (depth), 1 green, 2 red
      const int rgb = 2 - c;            // the same colour in torchvision's R, G, B order
      // t_rgb = (p / 255 - mean) / std and p = x_c + input_mean_c, so t = x_c / (255 std) + (mu_c / 255 - mean) / std:
      // the first term scales the weight, the second is a constant input that the bias absorbs.
      const double scale = 1.0 / (255.0 * kTorchvisionStd[rgb]);
      const double offset = (input_mean[c] / 255.0 - kTorchvisionMean[rgb]) / kTorchvisionStd[rgb];
      for (int64_t k = 0; k < taps; ++k) {
        const double v = weight_rgb.data()[(o * 3 + rgb) * taps + k];
        w.data()[(o * 3 + c) * taps + k] = static_cast<float>(v * scale);
        folded += v * offset;
      }
    }
    b.data()[o] = static_cast<float>(folded);
  }
  *weight_bgr = w;
  *bias_bgr = b;
}

Vgg16File read_torchvision_vgg16(const std::filesystem::path& path, const std::array<double, 3>& input_mean) {
  const WeightsFile file = read_weights(path);
  const auto source = file.attributes.find("affctx_source");
  if (source == file.attributes.end() || source->second != "torchvision_vgg16")
    throw std::runtime_error(path.string() + ": no root attribute affctx_source = torchvision_vgg16: not a file of "
                             "scripts/convert_torchvision_vgg16.py");
  Vgg16File out;
  out.format = PretrainedFormat::kTorchvision;
  out.path = path;
  std::map<std::string, Tensor> by_name;
  for (const auto& [name, tensor] : file.tensors) {
    out.tensors.push_back(name);
    by_name[name] = tensor;
  }
  for (const auto& [prefix, caffe] : torchvision_table()) {
    const auto w = by_name.find(prefix + ".weight");
    const auto b = by_name.find(prefix + ".bias");
    if (w == by_name.end() && b == by_name.end()) continue;
    if (w == by_name.end() || b == by_name.end())
      throw std::runtime_error(path.string() + ": " + prefix + " has a weight or a bias but not both");
    Vgg16Layer layer{w->second, b->second, {prefix + ".weight", prefix + ".bias"}};
    if (caffe == "conv1_1") {
      try {
        torchvision_conv1_1_to_caffe(w->second, b->second, input_mean, &layer.weight, &layer.bias);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path.string() + ": " + e.what());
      }
    }
    out.layers[caffe] = std::move(layer);
  }
  char note[400];
  std::snprintf(note, sizeof note,
                "torchvision's conv1_1 converted to our input: channels R, G, B -> B (depth), G, R, each divided by "
                "255 x std (%.3f, %.3f, %.3f), the means folded into the bias for our input means (%.2f, %.2f, "
                "%.2f): exact away from the zero-padded border",
                kTorchvisionStd[2], kTorchvisionStd[1], kTorchvisionStd[0], input_mean[0], input_mean[1],
                input_mean[2]);
  out.notes.push_back(note);
  return out;
}

}  // namespace affctx::train
