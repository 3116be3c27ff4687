// make_fuzz_corpus OUT_DIR: writes the binary seed files of the fuzz corpus (tests/fuzz/corpus/<target>/) with the
// project's own writers and, for the formats other tools write, in their layouts: small label and rank .mat files
// (v5 and v7.3), images (16-bit depth PNG, JPEG, 8-bit PNG), a weights file, a checkpoint, a torchvision and a
// Keras VGG-16 file, caffemodels with the new and the old layer lists, and a table-top scene's JSON. The text seeds are copied from the
// project's own files by hand (docs/design/hardening.md). Built on request: cmake --build build --target
// make_fuzz_corpus.
#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "datasets/frame_io.h"
#include "datasets/mat_io.h"
#include "model/checkpoint.h"
#include "model/proto/caffe_weights.pb.h"
#include "model/weights_io.h"
#include "sim/tabletop.h"
#include "sim/tabletop_json.h"
#include "tests/model/weight_file_writers.h"

namespace {

namespace fs = std::filesystem;
using namespace affctx;

Tensor ramp(const Shape& shape) {
  Tensor t = Tensor::zeros(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = 0.01f * static_cast<float>(i % 17) - 0.05f;
  return t;
}

void write_mats(const fs::path& dir) {
  cv::Mat label(6, 8, CV_8U, cv::Scalar(0));
  label(cv::Rect(2, 1, 4, 3)).setTo(1);
  label(cv::Rect(5, 2, 2, 2)).setTo(4);
  std::vector<cv::Mat> ranks(7);
  for (int k = 0; k < 7; ++k) ranks[k] = (label == k + 1) / 255;
  datasets::write_label_mat((dir / "label_v5.mat").string(), label, datasets::MatVersion::kV5);
  datasets::write_label_mat((dir / "label_v73.mat").string(), label, datasets::MatVersion::kV73);
  datasets::write_rank_mat((dir / "rank_v5.mat").string(), ranks, datasets::MatVersion::kV5);
  datasets::write_rank_mat((dir / "rank_v73.mat").string(), ranks, datasets::MatVersion::kV73);
  cv::Mat umd(480, 640, CV_8U, cv::Scalar(0));
  umd(cv::Rect(200, 150, 120, 90)).setTo(1);
  umd(cv::Rect(300, 180, 60, 40)).setTo(5);
  datasets::write_label_mat((dir / "label_umd_v5.mat").string(), umd, datasets::MatVersion::kV5);
}

void write_images(const fs::path& dir) {
  cv::Mat depth(6, 8, CV_16U);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) depth.at<uint16_t>(y, x) = static_cast<uint16_t>(x == 3 ? 0 : 700 + 9 * x + y);
  cv::Mat bgr(6, 8, CV_8UC3, cv::Scalar(40, 120, 200));
  bgr(cv::Rect(2, 2, 3, 3)).setTo(cv::Scalar(250, 10, 90));
  datasets::write_image_atomically(dir / "depth16.png", depth);
  datasets::write_image_atomically(dir / "colour.jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, 90});
  datasets::write_image_atomically(dir / "colour.png", bgr);
  cv::Mat grey;
  cv::extractChannel(bgr, grey, 1);
  datasets::write_image_atomically(dir / "grey8.png", grey);
}

void write_hdf5(const fs::path& dir) {
  const train::NamedTensors tensors{{"backbone.conv1_1.weight", ramp({2, 3, 3, 3})},
                                    {"backbone.conv1_1.bias", ramp({2})}};
  train::save_weights(dir / "weights.h5", train::WeightsFile{tensors, {{"backbone.conv1_1.weight", ramp({2, 3, 3, 3})}},
                                                             {{"iteration", "40"}, {"seed", "1"}}});
  const fs::path run = dir / "run";
  const fs::path checkpoint = train::CheckpointDir(run, 1).save(40, tensors, tensors, {{"rng", "12345"}});
  fs::rename(checkpoint, dir / "checkpoint.h5");
  fs::remove_all(run);
  train::save_weights(dir / "torchvision.h5",
                      train::WeightsFile{{{"features.0.weight", ramp({2, 3, 3, 3})}, {"features.0.bias", ramp({2})}},
                                         {},
                                         {{"affctx_source", "torchvision_vgg16"}}});

  // Keras: layer_names at the root, each layer's weight_names, kernels (kh, kw, in, out) in subgroups.
  H5::H5File keras((dir / "keras.h5").string(), H5F_ACC_TRUNC);
  testing::write_names(keras, "layer_names", {"input_1", "block1_conv1", "block1_pool"});
  for (const char* layer : {"input_1", "block1_conv1", "block1_pool"}) {
    H5::Group group = keras.createGroup(layer);
    if (std::string(layer) != "block1_conv1") {
      testing::write_names(group, "weight_names", {});
      continue;
    }
    testing::write_names(group, "weight_names", {"block1_conv1/kernel:0", "block1_conv1/bias:0"});
    const Tensor kernel = ramp({3, 3, 3, 2}), bias = ramp({2});
    testing::write_dataset(group, "block1_conv1/kernel:0", {3, 3, 3, 2},
                           std::vector<float>(kernel.data(), kernel.data() + kernel.numel()));
    testing::write_dataset(group, "block1_conv1/bias:0", {2}, std::vector<float>(bias.data(), bias.data() + 2));
  }
}

void write_caffemodels(const fs::path& dir) {
  caffe::NetParameter current, old;
  current.set_name("VGG_ILSVRC_16_layers");
  old.set_name("VGG_ILSVRC_16_layers");
  for (const char* name : {"conv1_1", "conv1_2", "fc8"}) {
    const bool conv = name[0] == 'c';
    const Tensor weight = conv ? ramp({2, conv && name[6] == '2' ? 2 : 3, 3, 3}) : ramp({3, 4}), bias = ramp({weight.size(0)});
    caffe::LayerParameter* layer = current.add_layer();
    layer->set_name(name);
    layer->set_type(conv ? "Convolution" : "InnerProduct");
    testing::set_blob(layer->add_blobs(), weight, false);
    testing::set_blob(layer->add_blobs(), bias, false);
    caffe::V1LayerParameter* v1 = old.add_layers();
    v1->set_name(name);
    v1->set_type(conv ? caffe::V1LayerParameter::CONVOLUTION : caffe::V1LayerParameter::INNER_PRODUCT);
    testing::set_blob(v1->add_blobs(), weight, true);
    testing::set_blob(v1->add_blobs(), bias, true);
  }
  std::ofstream a(dir / "layer.caffemodel", std::ios::binary), b(dir / "layers_v1.caffemodel", std::ios::binary);
  if (!current.SerializeToOstream(&a) || !old.SerializeToOstream(&b)) throw std::runtime_error("cannot write caffemodels");
}

void write_tabletop_scene(const fs::path& dir) {
  sim::TabletopSpec spec;
  for (const char* name : {"mug", "knife"}) spec.objects.push_back({name, std::nullopt});
  spec.props.push_back({"peg", std::nullopt});
  spec.camera.intrinsics = CameraIntrinsics().resized(320, 240);
  spec.table_half_size = sim::Vec2(0.35, 0.45);
  spec.depth_noise = false;
  std::ofstream(dir / "tabletop_scene.json") << sim::tabletop_json(sim::make_tabletop(spec, 7)).dump() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_corpus OUT_DIR (e.g. tests/fuzz/corpus)\n");
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* target : {"mat", "image", "hdf5", "caffemodel", "scene_json"}) fs::create_directories(out / target);
  write_mats(out / "mat");
  write_images(out / "image");
  write_hdf5(out / "hdf5");
  write_caffemodels(out / "caffemodel");
  write_tabletop_scene(out / "scene_json");
  std::printf("make_fuzz_corpus: binary seeds written under %s\n", out.c_str());
  return 0;
}
