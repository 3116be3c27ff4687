// HDF5 files: weights and checkpoints (model/weights_io.h, model/checkpoint.h), and the ImageNet VGG-16 files of
// Keras and of scripts/convert_torchvision_vgg16.py (model/vgg16_file.h), with the format detection that picks one.
#include "model/checkpoint.h"
#include "model/vgg16_file.h"
#include "model/weights_io.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(hdf5) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_weights.h5");
  fuzz::expect_contract_on_file("read_weights", file, [&] { train::read_weights(file); });
  fuzz::expect_contract_on_file("CheckpointDir::load", file, [&] { train::CheckpointDir::load(file); });
  fuzz::expect_contract_on_file("detect_pretrained_format", file, [&] { train::detect_pretrained_format(file); });
  fuzz::expect_contract_on_file("read_keras_vgg16", file, [&] { train::read_keras_vgg16(file); });
  fuzz::expect_contract_on_file("read_torchvision_vgg16", file,
                                [&] { train::read_torchvision_vgg16(file, {103.939, 116.779, 123.68}); });
}
