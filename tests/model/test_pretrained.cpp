// Importing ImageNet VGG-16 weights (model/pretrained.h, model/vgg16_file.h): tiny files of each format, written
// here in the real layouts (a caffemodel through the generated protobuf classes, old and new layer lists; Keras
// HDF5 through the HDF5 C++ API with its layer_names / weight_names attributes, with and without the top, in
// both naming schemes; a torchvision state dict through scripts/convert_torchvision_vgg16.py when python3-torch is
// installed), imported into a width-1/8 network and checked element by element against the Caffe-layout tensors
// they were made from; torchvision's conv1_1 conversion checked numerically on an image; the refusals.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>

#include "layers/affcontext.h"
#include "tests/model/weight_file_writers.h"
#include "tests/run_affctx.h"
#include "tests/small_affcontext.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"
#include "model/pretrained.h"
#include "model/proto/caffe_weights.pb.h"
#include "train/trainer.h"
#include "model/weights_io.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;
using affctx::testing::write_dataset;
using affctx::testing::set_blob;
using affctx::testing::write_names;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The network the tests import into: width 1/8 (8, 16, 32, 64, 64 channels), fc6/fc7 32 wide on 64 x 7 x 7.
AffContextConfig tiny_config() {
  AffContextConfig c = testing::small_affcontext_config();
  c.input_std = 1;
  return c;
}

struct Layer {
  Tensor weight, bias;
};
using Vgg = std::map<std::string, Layer>;  // Caffe names and layouts

Tensor random_tensor(const Shape& shape, Rng& rng) {
  Tensor t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = static_cast<float>(rng.normal(0.0, 0.1));
  return t;
}

// A VGG-16 whose widths are 64..512 x `width`, fc6/fc7 `fc` wide, fc8 10 wide, in Caffe's layouts.
Vgg tiny_vgg(double width, int fc, uint64_t seed = 5) {
  Rng rng(seed);
  Vgg vgg;
  const int base[5] = {64, 128, 256, 512, 512};
  int64_t c_in = 3;
  size_t i = 0;
  const std::vector<std::string>& convs = vgg16_conv_names();
  for (int s = 0; s < 5; ++s) {
    const int64_t c_out = std::lround(base[s] * width);
    const int depth = s < 2 ? 2 : 3;
    for (int k = 0; k < depth; ++k, ++i) {
      vgg[convs[i]] = {random_tensor({c_out, c_in, 3, 3}, rng), random_tensor({c_out}, rng)};
      c_in = c_out;
    }
  }
  vgg["fc6"] = {random_tensor({fc, c_in * 49}, rng), random_tensor({fc}, rng)};
  vgg["fc7"] = {random_tensor({fc, fc}, rng), random_tensor({fc}, rng)};
  vgg["fc8"] = {random_tensor({10, fc}, rng), random_tensor({10}, rng)};
  return vgg;
}

const std::vector<std::string> kLayerOrder = [] {
  std::vector<std::string> names = vgg16_conv_names();
  for (const char* fc : {"fc6", "fc7", "fc8"}) names.push_back(fc);
  return names;
}();

// ---- Caffe ----

// The old file (V1 `layers`, enum types, 4-D dims, non-parameter layers in between) or a new one (`layer`).
void write_caffemodel(const fs::path& path, const Vgg& vgg, bool old_layers, bool with_top = true) {
  caffe::NetParameter net;
  net.set_name("VGG_ILSVRC_16_layers");
  for (const std::string& name : kLayerOrder) {
    if (!with_top && name.rfind("fc", 0) == 0) continue;
    const Layer& l = vgg.at(name);
    const bool conv = name.rfind("conv", 0) == 0;
    if (old_layers) {
      caffe::V1LayerParameter* layer = net.add_layers();
      layer->set_name(name);
      layer->set_type(conv ? caffe::V1LayerParameter::CONVOLUTION : caffe::V1LayerParameter::INNER_PRODUCT);
      set_blob(layer->add_blobs(), l.weight, true);
      set_blob(layer->add_blobs(), l.bias, true);
      caffe::V1LayerParameter* relu = net.add_layers();
      relu->set_name("relu" + name.substr(name.find_first_of("0123456789")));
      relu->set_type(caffe::V1LayerParameter::RELU);
    } else {
      caffe::LayerParameter* layer = net.add_layer();
      layer->set_name(name);
      layer->set_type(conv ? "Convolution" : "InnerProduct");
      set_blob(layer->add_blobs(), l.weight, false);
      set_blob(layer->add_blobs(), l.bias, false);
      caffe::LayerParameter* relu = net.add_layer();
      relu->set_name("relu" + name.substr(name.find_first_of("0123456789")));
      relu->set_type("ReLU");
    }
  }
  std::ofstream out(path, std::ios::binary);
  ASSERT_TRUE(net.SerializeToOstream(&out));
}

// ---- Keras ----

// Keras's layouts from Caffe's: conv (kh, kw, in, out); dense (in, out), fc1's rows in (h, w, c) order.
std::vector<float> keras_conv(const Tensor& w) {
  const int64_t o_n = w.size(0), i_n = w.size(1), kh = w.size(2), kw = w.size(3);
  std::vector<float> k(w.numel());
  for (int64_t o = 0; o < o_n; ++o)
    for (int64_t i = 0; i < i_n; ++i)
      for (int64_t y = 0; y < kh; ++y)
        for (int64_t x = 0; x < kw; ++x) k[((y * kw + x) * i_n + i) * o_n + o] = w.data()[((o * i_n + i) * kh + y) * kw + x];
  return k;
}

std::vector<float> keras_dense(const Tensor& w, int64_t grid_channels) {
  const int64_t o_n = w.size(0), i_n = w.size(1);
  std::vector<float> k(w.numel());
  const int64_t side = grid_channels > 0 ? std::lround(std::sqrt(i_n / grid_channels)) : 0;
  for (int64_t o = 0; o < o_n; ++o)
    for (int64_t i = 0; i < i_n; ++i) {
      int64_t row = i;
      if (grid_channels > 0) {  // Caffe column i = (c, h, w) -> Keras row (h, w, c)
        const int64_t c = i / (side * side), h = (i / side) % side, x = i % side;
        row = (h * side + x) * grid_channels + c;
      }
      k[row * o_n + o] = w.data()[o * i_n + i];
    }
  return k;
}

// new_names: "block1_conv1/kernel:0" (newer Keras) instead of "block1_conv1_W_1:0" (the original release).
void write_keras(const fs::path& path, const Vgg& vgg, bool with_top, bool new_names) {
  H5::H5File file(path.string(), H5F_ACC_TRUNC);
  std::vector<std::string> layers{"input_1"};
  std::map<std::string, std::string> keras_of;
  for (int s = 1, i = 0; s <= 5; ++s) {
    for (int k = 1; k <= (s < 3 ? 2 : 3); ++k, ++i) {
      const std::string name = "block" + std::to_string(s) + "_conv" + std::to_string(k);
      layers.push_back(name);
      keras_of[name] = vgg16_conv_names()[i];
    }
    layers.push_back("block" + std::to_string(s) + "_pool");
  }
  if (with_top) {
    for (const char* l : {"flatten", "fc1", "fc2", "predictions"}) layers.push_back(l);
    keras_of["fc1"] = "fc6", keras_of["fc2"] = "fc7", keras_of["predictions"] = "fc8";
  }
  write_names(file, "layer_names", layers);
  {
    H5::StrType type(H5::PredType::C_S1, 10);
    file.createAttribute("backend", type, H5::DataSpace()).write(type, std::string("tensorflow"));
  }
  const int64_t pool5 = vgg.at("conv5_3").weight.size(0);
  for (const std::string& layer : layers) {
    H5::Group group = file.createGroup(layer);
    const auto caffe = keras_of.find(layer);
    if (caffe == keras_of.end()) {
      write_names(group, "weight_names", {});
      continue;
    }
    const Layer& l = vgg.at(caffe->second);
    const std::string w = new_names ? layer + "/kernel:0" : layer + "_W_1:0";
    const std::string b = new_names ? layer + "/bias:0" : layer + "_b_1:0";
    write_names(group, "weight_names", {w, b});
    const Shape& s = l.weight.shape();
    if (s.size() == 4) {
      write_dataset(group, w, {hsize_t(s[2]), hsize_t(s[3]), hsize_t(s[1]), hsize_t(s[0])}, keras_conv(l.weight));
    } else {
      write_dataset(group, w, {hsize_t(s[1]), hsize_t(s[0])}, keras_dense(l.weight, layer == "fc1" ? pool5 : 0));
    }
    write_dataset(group, b, {hsize_t(l.bias.numel())}, std::vector<float>(l.bias.data(), l.bias.data() + l.bias.numel()));
  }
}

// ---- checks ----

const Tensor& param(const std::vector<NamedParameter>& params, const std::string& name) {
  for (const auto& [n, v] : params)
    if (n == name) return v.value();
  throw std::runtime_error("no parameter " + name);
}

void expect_equal(const Tensor& got, const Tensor& want, const std::string& what) {
  ASSERT_EQ(got.shape(), want.shape()) << what;
  int64_t wrong = 0;
  for (int64_t i = 0; i < got.numel(); ++i) wrong += got.data()[i] != want.data()[i];
  EXPECT_EQ(wrong, 0) << what << ": " << wrong << " of " << got.numel() << " elements differ";
}

// Every conv (and fc6/fc7 when `fc`) of the network equals the Caffe-layout original, element by element.
void expect_imported(const std::vector<NamedParameter>& params, const Vgg& vgg, bool fc) {
  for (const std::string& conv : vgg16_conv_names()) {
    expect_equal(param(params, "backbone." + conv + ".weight"), vgg.at(conv).weight, conv);
    expect_equal(param(params, "backbone." + conv + ".bias"), vgg.at(conv).bias, conv);
  }
  if (!fc) return;
  for (const char* f : {"fc6", "fc7"}) {
    expect_equal(param(params, std::string("detection.") + f + ".weight"), vgg.at(f).weight, f);
    expect_equal(param(params, std::string("detection.") + f + ".bias"), vgg.at(f).bias, f);
  }
}

bool kept(const ImportReport& r, const std::string& name) {
  for (const auto& [n, why] : r.kept)
    if (n == name) return true;
  return false;
}

ImportReport import_into_tiny(const fs::path& file, const AffContextConfig& config, std::vector<NamedParameter>* out,
                              std::unique_ptr<AffContext>* holder, PretrainedFormat format = PretrainedFormat::kAuto) {
  Rng rng(1);
  *holder = std::make_unique<AffContext>(config, rng);
  *out = (*holder)->named_parameters();
  return import_pretrained(file, config, *out, format);
}

TEST(Pretrained, CaffemodelWithTheOldAndTheNewLayerListImportsElementByElement) {
  TempDir dir;
  const Vgg vgg = tiny_vgg(0.125, 32);
  for (const bool old_layers : {true, false}) {
    SCOPED_TRACE(old_layers ? "V1 layers" : "layer");
    const fs::path file = dir / (old_layers ? "old.caffemodel" : "new.caffemodel");
    write_caffemodel(file, vgg, old_layers);
    std::vector<NamedParameter> params;
    std::unique_ptr<AffContext> model;
    const ImportReport r = import_into_tiny(file, tiny_config(), &params, &model);
    EXPECT_EQ(r.format, PretrainedFormat::kCaffe);
    expect_imported(params, vgg, /*fc=*/true);
    EXPECT_EQ(r.filled.size(), 30u);  // 13 convs and fc6, fc7: weight and bias each
    EXPECT_EQ(r.unused, (std::vector<std::string>{"fc8/blobs[0]", "fc8/blobs[1]"}));
    EXPECT_EQ(r.filled.size() + r.kept.size(), params.size());
    EXPECT_TRUE(kept(r, "rpn.conv.weight"));
    EXPECT_TRUE(kept(r, "detection.cls.weight"));
    if (old_layers) std::cout << "--- Caffe import report (tiny file, V1 layers)\n" << r.text();
  }
}

TEST(Pretrained, KerasWithAndWithoutTheTopInBothNamingSchemesImportsElementByElement) {
  TempDir dir;
  const Vgg vgg = tiny_vgg(0.125, 32);
  for (const bool with_top : {true, false}) {
    for (const bool new_names : {false, true}) {
      SCOPED_TRACE(std::string(with_top ? "top" : "notop") + (new_names ? ", kernel:0 names" : ", _W_1:0 names"));
      const fs::path file = dir / "keras.h5";
      write_keras(file, vgg, with_top, new_names);
      std::vector<NamedParameter> params;
      std::unique_ptr<AffContext> model;
      const ImportReport r = import_into_tiny(file, tiny_config(), &params, &model);
      EXPECT_EQ(r.format, PretrainedFormat::kKeras);
      expect_imported(params, vgg, with_top);
      EXPECT_EQ(r.filled.size(), with_top ? 30u : 26u);
      if (with_top) {
        const std::vector<std::string> unused = new_names
            ? std::vector<std::string>{"predictions/predictions/kernel:0", "predictions/predictions/bias:0"}
            : std::vector<std::string>{"predictions/predictions_W_1:0", "predictions/predictions_b_1:0"};
        EXPECT_EQ(r.unused, unused);
      } else {
        EXPECT_TRUE(r.unused.empty());
        EXPECT_TRUE(kept(r, "detection.fc6.weight"));
        EXPECT_TRUE(kept(r, "detection.fc7.bias"));
      }
      if (with_top && !new_names) std::cout << "--- Keras import report (tiny file, with top)\n" << r.text();
      if (!with_top && new_names) std::cout << "--- Keras import report (tiny file, notop)\n" << r.text();
    }
  }
}

// A torchvision-layout copy of `vgg` (conv1_1 in torchvision's own convention, i.e. the raw tensors).
NamedTensors torchvision_state(const Vgg& vgg) {
  const std::vector<int> index{0, 2, 5, 7, 10, 12, 14, 17, 19, 21, 24, 26, 28};
  NamedTensors state;
  for (size_t i = 0; i < index.size(); ++i) {
    const Layer& l = vgg.at(vgg16_conv_names()[i]);
    state.emplace_back("features." + std::to_string(index[i]) + ".weight", l.weight);
    state.emplace_back("features." + std::to_string(index[i]) + ".bias", l.bias);
  }
  const char* fc[3] = {"fc6", "fc7", "fc8"};
  for (int i = 0; i < 3; ++i) {
    state.emplace_back("classifier." + std::to_string(3 * i) + ".weight", vgg.at(fc[i]).weight);
    state.emplace_back("classifier." + std::to_string(3 * i) + ".bias", vgg.at(fc[i]).bias);
  }
  return state;
}

TEST(Pretrained, TorchvisionStateDictThroughTheScriptImportsWithConv1_1Converted) {
  if (std::system("/usr/bin/python3 -c 'import torch, h5py' >/dev/null 2>&1") != 0) {
    std::cout << "[  SKIPPED ] the torchvision route needs Debian's python3-torch and python3-h5py "
                 "(scripts/install_deps.sh --python); it is untested here\n";
    GTEST_SKIP() << "python3-torch or python3-h5py is not installed";
  }
  TempDir dir;
  const Vgg vgg = tiny_vgg(0.125, 32);
  // The state dict as torch.save writes it: the tensors go through an HDF5 file into Python, out as a .pth.
  WeightsFile raw;
  raw.tensors = torchvision_state(vgg);
  save_weights(dir / "raw.h5", raw);
  const std::string make_pth =
      "/usr/bin/python3 -c \"import sys, torch, h5py; f = h5py.File(sys.argv[1], 'r'); "
      "torch.save({k: torch.from_numpy(f[k][()]) for k in f.keys()}, sys.argv[2])\" " +
      (dir / "raw.h5").string() + " " + (dir / "vgg16.pth").string();
  ASSERT_EQ(std::system(make_pth.c_str()), 0);
  const std::string convert = "/usr/bin/python3 " AFFCTX_SOURCE_DIR "/scripts/convert_torchvision_vgg16.py " +
                              (dir / "vgg16.pth").string() + " " + (dir / "vgg16_tv.h5").string() + " >/dev/null";
  ASSERT_EQ(std::system(convert.c_str()), 0);

  std::vector<NamedParameter> params;
  std::unique_ptr<AffContext> model;
  const ImportReport r = import_into_tiny(dir / "vgg16_tv.h5", tiny_config(), &params, &model);
  EXPECT_EQ(r.format, PretrainedFormat::kTorchvision);
  Vgg expected = vgg;
  torchvision_conv1_1_to_caffe(vgg.at("conv1_1").weight, vgg.at("conv1_1").bias, input_means(),
                               &expected["conv1_1"].weight, &expected["conv1_1"].bias);
  expect_imported(params, expected, /*fc=*/true);
  EXPECT_EQ(r.filled.size(), 30u);
  EXPECT_EQ(r.unused, (std::vector<std::string>{"classifier.6.bias", "classifier.6.weight"}));
  std::cout << "--- torchvision import report (tiny state dict through the script)\n" << r.text();
}

// conv2d of one [3, H, W] image in double, 3x3, zero padding 1: out [c_out, H, W].
std::vector<double> conv3x3(const std::vector<double>& image, int h, int w, const Tensor& weight, const Tensor& bias) {
  const int64_t c_out = weight.size(0);
  std::vector<double> out(c_out * h * w);
  for (int64_t o = 0; o < c_out; ++o)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = bias.data()[o];
        for (int c = 0; c < 3; ++c)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int yy = y + dy, xx = x + dx;
              if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
              s += weight.data()[((o * 3 + c) * 3 + dy + 1) * 3 + dx + 1] * image[(c * h + yy) * w + xx];
            }
        out[(o * h + y) * w + x] = s;
      }
  return out;
}

TEST(Pretrained, ConvertedTorchvisionConv1_1OnACaffePreprocessedImageEqualsTheOriginalOnTorchvisionsInTheInterior) {
  Rng rng(11);
  const Tensor weight = random_tensor({64, 3, 3, 3}, rng), bias = random_tensor({64}, rng);
  Tensor w_bgr, b_bgr;
  const std::array<double, 3> means = input_means();  // depth (blue's slot), green, red
  torchvision_conv1_1_to_caffe(weight, bias, means, &w_bgr, &b_bgr);
  const int h = 9, w = 11;
  std::vector<double> rgb(3 * h * w), torch_input(3 * h * w), caffe_input(3 * h * w);
  for (double& p : rgb) p = std::floor(rng.uniform(0, 256));  // 8-bit pixels
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < h * w; ++i) {
      // torchvision: RGB / 255, minus mean, over std. Caffe (ours): B, G, R order minus our means.
      torch_input[c * h * w + i] = (rgb[c * h * w + i] / 255.0 - kTorchvisionMean[c]) / kTorchvisionStd[c];
      caffe_input[c * h * w + i] = rgb[(2 - c) * h * w + i] - means[c];
    }
  const std::vector<double> original = conv3x3(torch_input, h, w, weight, bias);
  const std::vector<double> converted = conv3x3(caffe_input, h, w, w_bgr, b_bgr);
  double worst_interior = 0, worst_border = 0;
  for (int o = 0; o < 64; ++o)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d = std::abs(original[(o * h + y) * w + x] - converted[(o * h + y) * w + x]);
        const bool border = y == 0 || x == 0 || y == h - 1 || x == w - 1;
        (border ? worst_border : worst_interior) = std::max(border ? worst_border : worst_interior, d);
      }
  std::cout << "largest difference of 64 x " << (h - 2) * (w - 2) << " interior outputs: " << worst_interior
            << " (border: " << worst_border << ")\n";
  EXPECT_LT(worst_interior, 1e-4);
  // The border differs: our zero padding is the mean colour, torchvision's is its own zero. Shown so that the
  // interior check is known to be the only exact part.
  EXPECT_GT(worst_border, 1e-3);
}

TEST(Pretrained, RefusalsSayWhatToChange) {
  TempDir dir;
  const fs::path file = dir / "vgg.caffemodel";
  write_caffemodel(file, tiny_vgg(0.125, 32), true);
  std::vector<NamedParameter> params;
  std::unique_ptr<AffContext> model;

  AffContextConfig scratch = tiny_config();
  scratch.input_std = 60;
  const std::string std_error = error_of<PretrainedError>([&] { import_into_tiny(file, scratch, &params, &model); });
  EXPECT_TRUE(contains(std_error, "model.input_std: 60")) << std_error;
  EXPECT_TRUE(contains(std_error, "set model.input_std: 1")) << std_error;

  AffContextConfig wider = tiny_config();
  wider.backbone_width = 0.25;  // the file is 1/8 wide: every conv's shape differs
  const std::string width_error = error_of<PretrainedError>([&] { import_into_tiny(file, wider, &params, &model); });
  EXPECT_TRUE(contains(width_error, "backbone.conv1_1.weight is [16,3,3,3] here, the file's conv1_1 [8,3,3,3] (and 12 more of the 13 convs)"))
      << width_error;
  EXPECT_TRUE(contains(width_error, "set model.backbone_width: 1")) << width_error;
  // Nothing was copied before the refusal: the network is as it was initialised.
  Rng rng(1);
  const AffContext fresh(wider, rng);
  expect_equal(param(params, "backbone.conv3_1.weight"), param(fresh.named_parameters(), "backbone.conv3_1.weight"),
               "conv3_1 after a refused import");
}

TEST(Pretrained, Fc6AndFc7KeepTheirInitialisationWhenTheHeadIsNarrowerAndTheReportSaysWhy) {
  TempDir dir;
  const fs::path file = dir / "vgg.caffemodel";
  const Vgg vgg = tiny_vgg(0.125, 48);  // the file's fc6/fc7 are 48 wide, the network's 32
  write_caffemodel(file, vgg, false);
  std::vector<NamedParameter> params;
  std::unique_ptr<AffContext> model;
  const ImportReport r = import_into_tiny(file, tiny_config(), &params, &model);
  expect_imported(params, vgg, /*fc=*/false);
  EXPECT_EQ(r.filled.size(), 26u);
  EXPECT_TRUE(kept(r, "detection.fc6.weight"));
  EXPECT_TRUE(contains(r.text(), "model.fc_dim 32")) << r.text();
  EXPECT_EQ(r.unused.size(), 6u);  // fc6, fc7, fc8
}

TEST(Pretrained, AnImportedWeightsFileLoadsByName) {
  TempDir dir;
  const fs::path file = dir / "vgg.caffemodel";
  const Vgg vgg = tiny_vgg(0.125, 32);
  write_caffemodel(file, vgg, true);
  std::vector<NamedParameter> params;
  std::unique_ptr<AffContext> model;
  const ImportReport first = import_into_tiny(file, tiny_config(), &params, &model);
  WeightsFile imported;  // what `affctx weights import --out` writes: only the filled tensors
  for (const std::string& name : first.filled_names()) imported.tensors.emplace_back(name, param(params, name));
  save_weights(dir / "imported.h5", imported);
  const ImportReport again = import_into_tiny(dir / "imported.h5", tiny_config(), &params, &model);
  EXPECT_EQ(again.format, PretrainedFormat::kAffctx);
  EXPECT_EQ(again.filled.size(), 30u);
  expect_imported(params, vgg, /*fc=*/true);
}

TEST(Pretrained, FormatsAreDetectedFromTheContents) {
  TempDir dir;
  const Vgg vgg = tiny_vgg(0.125, 32);
  write_caffemodel(dir / "a.bin", vgg, true, /*with_top=*/false);
  write_keras(dir / "b.bin", vgg, false, false);
  WeightsFile ours;
  ours.tensors = {{"backbone.conv1_1.bias", vgg.at("conv1_1").bias}};
  save_weights(dir / "c.bin", ours);
  EXPECT_EQ(detect_pretrained_format(dir / "a.bin"), PretrainedFormat::kCaffe);
  EXPECT_EQ(detect_pretrained_format(dir / "b.bin"), PretrainedFormat::kKeras);
  EXPECT_EQ(detect_pretrained_format(dir / "c.bin"), PretrainedFormat::kAffctx);
  write_text(dir / "d.bin", "not weights");
  EXPECT_THROW(read_caffe_vgg16(dir / "d.bin"), std::runtime_error);
}

TEST(Pretrained, ModelPretrainedIsImportedWhenATrainingStartsAndNotAtAResume) {
  TempDir dir;
  const fs::path file = dir / "vgg.caffemodel";
  const Vgg vgg = tiny_vgg(0.125, 32);  // the loop tests' network: width 1/8, fc_dim 32
  write_caffemodel(file, vgg, true);
  const std::vector<std::string> extra{"model.pretrained=" + file.string(), "model.input_std=1",
                                       "solver.lr_mult.backbone.conv1_*=0", "solver.lr_mult.backbone.conv2_*=0",
                                       "checkpoint.interval=2"};
  const Experiment ex = tiny_experiment(dir / "run", 2, extra);
  std::ostringstream log;
  TrainOptions options;
  options.log = &log;
  ASSERT_TRUE(run_training(ex, options).finished);
  EXPECT_TRUE(contains(log.str(), "imported 30 of")) << log.str();
  EXPECT_FALSE(contains(log.str(), "frozen parameters (lr_mult 0) were not loaded")) << log.str();
  EXPECT_TRUE(fs::exists(ex.output_dir / "import_report.txt"));
  // The frozen convs are the file's, unchanged by the two iterations.
  const WeightsFile trained = read_weights(ex.output_dir / "weights.h5");
  for (const auto& [name, t] : trained.tensors)
    if (name == "backbone.conv2_2.weight") expect_equal(t, vgg.at("conv2_2").weight, name);

  // A resume continues from the checkpoint and imports nothing.
  const Experiment more = tiny_experiment(dir / "run", 4, extra);
  std::ostringstream resumed;
  options.log = &resumed;
  options.resume = true;
  ASSERT_TRUE(run_training(more, options).finished);
  EXPECT_TRUE(contains(resumed.str(), "resuming from")) << resumed.str();
  EXPECT_FALSE(contains(resumed.str(), "imported")) << resumed.str();
}

TEST(Pretrained, ModelPretrainedWithTheFromScratchInputScalingIsAConfigErrorNamingTheLine) {
  TempDir dir;
  const fs::path config = dir / "x.yaml";
  write_text(config, "base: " AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml\nmodel:\n  pretrained: vgg.caffemodel\n");
  const std::string error = error_of<ConfigError>([&] { load_experiment(config); });
  EXPECT_TRUE(contains(error, "base_paper.yaml")) << error;  // where input_std: 60 is set
  EXPECT_TRUE(contains(error, "model.input_std: must be 1 with model.pretrained (" + config.string() + ":3)")) << error;
}

TEST(Pretrained, AffctxWeightsImportWritesTheImportedTensorsAndTheReport) {
  TempDir dir;
  const Vgg vgg = tiny_vgg(0.125, 32);
  write_keras(dir / "vgg16_notop.h5", vgg, /*with_top=*/false, /*new_names=*/false);
  const std::string config = AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml";
  const testing::Outcome ok = testing::run_affctx(
      "weights import --from " + testing::quoted((dir / "vgg16_notop.h5").string()) + " --config " + config +
      " --set model.input_std=1 --set model.fc_dim=32 --out " + testing::quoted((dir / "W.h5").string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(contains(ok.output, "imported 26 of")) << ok.output;
  // Each slow step says itself as it starts, and the last line says where the outputs are.
  EXPECT_TRUE(contains(ok.output, "weights import: building the network of " + config + "\n")) << ok.output;
  EXPECT_TRUE(contains(ok.output, "weights import: reading " + (dir / "vgg16_notop.h5").string() + " (")) << ok.output;
  EXPECT_TRUE(contains(ok.output, " MiB, keras)\n")) << ok.output;
  EXPECT_TRUE(contains(ok.output, "weights import: writing " + (dir / "W.h5").string() + "\n")) << ok.output;
  const std::string last_line = "wrote " + (dir / "W.h5").string() + " (26 tensors) and " +
                                (dir / "W.import.txt").string() + "\n";
  EXPECT_EQ(ok.output.substr(ok.output.size() - std::min(ok.output.size(), last_line.size())), last_line)
      << ok.output;
  EXPECT_TRUE(fs::exists(dir / "W.import.txt"));
  const WeightsFile written = read_weights(dir / "W.h5");
  EXPECT_EQ(written.tensors.size(), 26u);  // the imported tensors only
  EXPECT_EQ(written.attributes.count("import_report"), 1u);
  for (const auto& [name, t] : written.tensors)
    if (name == "backbone.conv4_2.weight") expect_equal(t, vgg.at("conv4_2").weight, name);

  // The shipped CPU config as it is: the from-scratch input scaling is refused, naming the key to change.
  const testing::Outcome refused = testing::run_affctx("weights import --from " +
                                                       testing::quoted((dir / "vgg16_notop.h5").string()) +
                                                       " --config " + config + " --out " +
                                                       testing::quoted((dir / "X.h5").string()));
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_TRUE(contains(refused.output, "set model.input_std: 1")) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "X.h5"));
}

}  // namespace
}  // namespace affctx::train
