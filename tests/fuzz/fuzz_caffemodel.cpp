// Caffe .caffemodel files (a caffe.NetParameter; model/proto/caffe_weights.proto), as ImageNet VGG-16 weights.
#include "model/vgg16_file.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(caffemodel) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_vgg16.caffemodel");
  fuzz::expect_contract_on_file("read_caffe_vgg16", file, [&] { train::read_caffe_vgg16(file); });
  fuzz::expect_contract_on_file("detect_pretrained_format", file, [&] { train::detect_pretrained_format(file); });
}
