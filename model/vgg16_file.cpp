// The names and formats of model/vgg16_file.h: the 13 convs, the format names and the detection of a file's format.
#include <H5Cpp.h>

#include <stdexcept>

#include "datasets/hdf5_file.h"
#include "datasets/hdf5_lock.h"
#include "model/vgg16_file.h"

namespace affctx::train {

const std::vector<std::string>& vgg16_conv_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    const int depth[5] = {2, 2, 3, 3, 3};
    for (int s = 1; s <= 5; ++s)
      for (int k = 1; k <= depth[s - 1]; ++k) out.push_back("conv" + std::to_string(s) + "_" + std::to_string(k));
    return out;
  }();
  return names;
}

PretrainedFormat parse_pretrained_format(const std::string& text) {
  if (text == "auto") return PretrainedFormat::kAuto;
  if (text == "caffe") return PretrainedFormat::kCaffe;
  if (text == "keras") return PretrainedFormat::kKeras;
  if (text == "torchvision") return PretrainedFormat::kTorchvision;
  if (text == "affctx") return PretrainedFormat::kAffctx;
  throw std::invalid_argument("weights format '" + text + "': expected auto, caffe, keras, torchvision or affctx");
}

std::string pretrained_format_name(PretrainedFormat format) {
  switch (format) {
    case PretrainedFormat::kAuto: return "auto";
    case PretrainedFormat::kCaffe: return "caffe";
    case PretrainedFormat::kKeras: return "keras";
    case PretrainedFormat::kTorchvision: return "torchvision";
    case PretrainedFormat::kAffctx: return "affctx";
  }
  return "?";
}

PretrainedFormat detect_pretrained_format(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path.string() + ": no such file");
  std::lock_guard<std::recursive_mutex> lock(datasets::hdf5_mutex());
  H5::Exception::dontPrint();
  bool hdf5 = false;
  try {
    hdf5 = H5::H5File::isHdf5(path.string());
  } catch (const H5::Exception&) {
    hdf5 = false;
  }
  if (!hdf5) return PretrainedFormat::kCaffe;
  try {
    const hid_t id = datasets::open_hdf5_read_only(path.string());
    if (id < 0) throw std::runtime_error(path.string() + ": cannot open as HDF5 (corrupt or truncated?)");
    const H5::H5File file(id);
    H5Fclose(id);  // `file` holds its own reference
    if (file.attrExists("layer_names")) return PretrainedFormat::kKeras;
    if (file.attrExists("affctx_source")) return PretrainedFormat::kTorchvision;
    if (file.attrExists("format_version")) return PretrainedFormat::kAffctx;
  } catch (const H5::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot read as HDF5: " + e.getDetailMsg());
  }
  throw std::runtime_error(path.string() + ": an HDF5 file that is neither Keras weights (root attribute "
                           "layer_names), nor scripts/convert_torchvision_vgg16.py's, nor affctx weights; give --format");
}

}  // namespace affctx::train
