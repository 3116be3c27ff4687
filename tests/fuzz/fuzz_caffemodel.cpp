// Caffe .caffemodel files (a caffe.NetParameter; model/proto/caffe_weights.proto), as ImageNet VGG-16 weights.
#include "model/vgg16_file.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(caffemodel) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_vgg16.caffemodel");
  const std::string name = file.filename().string();
  fuzz::expect_contract("read_caffe_vgg16", name, [&] { train::read_caffe_vgg16(file); });
  fuzz::expect_contract("detect_pretrained_format", name, [&] { train::detect_pretrained_format(file); });
}
