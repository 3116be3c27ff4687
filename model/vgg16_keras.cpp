// VGG-16 from a Keras HDF5 weights file (vgg16_weights_tf_dim_ordering_tf_kernels[_notop].h5; model/vgg16_file.h).
// The file says where its tensors are: the root attribute layer_names lists the layers, each layer group's
// attribute weight_names its datasets, by path inside the group ("block1_conv1_W_1:0" in the original release,
// "block1_conv1/kernel:0" in files re-saved by newer Keras). Names are read, never guessed; a weight is told from
// its bias by rank, which both naming schemes agree on.
#include <H5Cpp.h>

#include <stdexcept>

#include "core/input_limits.h"
#include "datasets/hdf5_file.h"
#include "datasets/hdf5_lock.h"
#include "model/vgg16_file.h"
#include "model/weights_io.h"

namespace affctx::train {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

// A string-array attribute, fixed-length (what h5py writes for numpy bytes arrays, as Keras does) or variable-length.
std::vector<std::string> read_string_list(const std::filesystem::path& path, const H5::Attribute& attribute) {
  // Keras writes an empty list as an empty float64 array (np.asarray([])): a layer without weights.
  if (attribute.getSpace().getSimpleExtentNpoints() == 0) return {};
  const H5::DataType type = attribute.getDataType();
  if (type.getClass() != H5T_STRING) fail(path, "attribute " + attribute.getName() + " is not a list of strings");
  const H5::StrType str = attribute.getStrType();
  const H5::DataSpace space = attribute.getSpace();
  const hssize_t n = space.getSimpleExtentNpoints();
  std::vector<std::string> out;
  const std::string what = "attribute " + attribute.getName();
  if (str.isVariableStr()) {
    check_declared_size(path, what, {static_cast<uint64_t>(n)}, sizeof(char*), false);
    std::vector<char*> raw(n);
    attribute.read(str, raw.data());
    for (char* s : raw) out.emplace_back(s ? s : "");
    H5Dvlen_reclaim(str.getId(), space.getId(), H5P_DEFAULT, raw.data());
  } else {
    const size_t len = str.getSize();
    check_declared_size(path, what, {static_cast<uint64_t>(n)}, len, false);
    std::vector<char> raw(n * len);
    attribute.read(str, raw.data());
    for (hssize_t i = 0; i < n; ++i) {
      const char* s = raw.data() + i * len;
      size_t used = 0;
      while (used < len && s[used] != '\0') ++used;  // NUL-padded (h5py) or space-padded strings
      while (used > 0 && s[used - 1] == ' ') --used;
      out.emplace_back(s, used);
    }
  }
  return out;
}

// Keras conv kernel (kh, kw, in, out) -> (out, in, kh, kw). Both are cross-correlations: no flip.
Tensor conv_kernel_to_caffe(const Tensor& k) {
  const int64_t kh = k.size(0), kw = k.size(1), c_in = k.size(2), c_out = k.size(3);
  Tensor w({c_out, c_in, kh, kw});
  for (int64_t y = 0; y < kh; ++y)
    for (int64_t x = 0; x < kw; ++x)
      for (int64_t i = 0; i < c_in; ++i)
        for (int64_t o = 0; o < c_out; ++o)
          w.data()[((o * c_in + i) * kh + y) * kw + x] = k.data()[((y * kw + x) * c_in + i) * c_out + o];
  return w;
}

// Keras dense kernel (in, out) -> (out, in); for fc1, whose inputs are Flatten() of a channels-last (h, w, c) grid,
// the inputs are also reordered to Caffe's (c, h, w): `channels` > 0 gives c (pool5's), h = w = sqrt(in / c).
Tensor dense_kernel_to_caffe(const std::filesystem::path& path, const Tensor& k, int64_t channels) {
  const int64_t n_in = k.size(0), n_out = k.size(1);
  Tensor w({n_out, n_in});
  if (channels <= 0) {
    for (int64_t i = 0; i < n_in; ++i)
      for (int64_t o = 0; o < n_out; ++o) w.data()[o * n_in + i] = k.data()[i * n_out + o];
    return w;
  }
  int64_t side = 0;
  while ((side + 1) * (side + 1) * channels <= n_in) ++side;
  if (side * side * channels != n_in)
    fail(path, "fc1 has " + std::to_string(n_in) + " inputs, not a square grid of " + std::to_string(channels) +
                   " channels (block5_conv3's)");
  for (int64_t y = 0; y < side; ++y)
    for (int64_t x = 0; x < side; ++x)
      for (int64_t c = 0; c < channels; ++c) {
        const int64_t keras_row = (y * side + x) * channels + c;
        const int64_t caffe_col = (c * side + y) * side + x;
        for (int64_t o = 0; o < n_out; ++o) w.data()[o * n_in + caffe_col] = k.data()[keras_row * n_out + o];
      }
  return w;
}

// Keras layer names -> Caffe's: block{s}_conv{k} -> conv{s}_{k}; fc1, fc2, predictions -> fc6, fc7, fc8.
std::string caffe_name_of(const std::string& keras) {
  if (keras == "fc1") return "fc6";
  if (keras == "fc2") return "fc7";
  if (keras == "predictions") return "fc8";
  for (int s = 1; s <= 5; ++s)
    for (int k = 1; k <= 3; ++k)
      if (keras == "block" + std::to_string(s) + "_conv" + std::to_string(k))
        return "conv" + std::to_string(s) + "_" + std::to_string(k);
  return "";
}

}  // namespace

Vgg16File read_keras_vgg16(const std::filesystem::path& path) {
  std::lock_guard<std::recursive_mutex> lock(datasets::hdf5_mutex());
  H5::Exception::dontPrint();
  Vgg16File out;
  out.format = PretrainedFormat::kKeras;
  out.path = path;
  try {
    const hid_t id = datasets::open_hdf5_read_only(path.string());
    if (id < 0) fail(path, "cannot open as HDF5 (corrupt or truncated?)");
    const H5::H5File file(id);
    H5Fclose(id);  // `file` holds its own reference
    if (!file.attrExists("layer_names"))
      fail(path, "no root attribute layer_names: not a Keras weights file (a whole saved model keeps its weights "
                 "under /model_weights; save_weights() writes the layout read here)");
    struct Raw {
      std::string keras_name;
      Tensor kernel, bias;
      std::vector<std::string> names;
    };
    std::vector<Raw> raw;
    for (const std::string& layer : read_string_list(path, file.openAttribute("layer_names"))) {
      const H5::Group group = file.openGroup(layer);
      if (!group.attrExists("weight_names")) fail(path, "layer group " + layer + " has no attribute weight_names");
      Raw r{layer, Tensor(), Tensor(), {}};
      for (const std::string& weight : read_string_list(path, group.openAttribute("weight_names"))) {
        const std::string name = layer + "/" + weight;
        out.tensors.push_back(name);
        Tensor t = read_dataset(path, group.getId(), weight);
        (t.dim() == 1 ? r.bias : r.kernel) = t;
        r.names.push_back(name);
      }
      if (!r.names.empty()) raw.push_back(std::move(r));
    }
    int64_t pool5_channels = 0;
    for (const Raw& r : raw)
      if (r.keras_name == "block5_conv3" && r.kernel.dim() == 4) pool5_channels = r.kernel.size(3);
    for (Raw& r : raw) {
      const std::string caffe = caffe_name_of(r.keras_name);
      if (caffe.empty()) continue;  // not a VGG-16 layer: reported as unused
      const bool conv = caffe.rfind("conv", 0) == 0;
      if (!r.kernel.defined() || !r.bias.defined() || r.kernel.dim() != (conv ? 4 : 2))
        fail(path, r.keras_name + ": expected a " + std::string(conv ? "4-D" : "2-D") + " kernel and a bias");
      Vgg16Layer v;
      if (conv) {
        v.weight = conv_kernel_to_caffe(r.kernel);
      } else {
        if (caffe == "fc6" && pool5_channels == 0) fail(path, "fc1 without block5_conv3: cannot reorder its inputs");
        v.weight = dense_kernel_to_caffe(path, r.kernel, caffe == "fc6" ? pool5_channels : 0);
      }
      v.bias = r.bias;
      v.file_names = r.names;
      out.layers[caffe] = std::move(v);
    }
  } catch (const H5::Exception& e) {
    fail(path, "cannot read as a Keras HDF5 weights file: " + e.getDetailMsg());
  }
  out.notes.push_back("Keras kernels (kh, kw, in, out) transposed to (out, in, kh, kw); dense kernels (in, out) to "
                      "(out, in), fc1's inputs reordered from (h, w, c) to (c, h, w)");
  return out;
}

}  // namespace affctx::train
