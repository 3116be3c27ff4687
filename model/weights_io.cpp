#include "model/weights_io.h"

#include <hdf5.h>

#include <algorithm>
#include <optional>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/input_limits.h"
#include "datasets/hdf5_file.h"
#include "datasets/hdf5_lock.h"

namespace affctx {
namespace train {
namespace {

using datasets::H5Handle;

constexpr const char* kOptimizerGroup = "optimizer";

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

void check_name(const std::filesystem::path& path, const std::string& name) {
  if (name.empty()) fail(path, "a tensor has an empty name");
  if (name.find('/') != std::string::npos) fail(path, "tensor name '" + name + "' contains '/'");
  if (name == kOptimizerGroup) fail(path, "tensor name 'optimizer' is reserved for the optimizer group");
}

void write_dataset(const std::filesystem::path& path, hid_t location, const std::string& name,
                   const Tensor& tensor) {
  if (!tensor.defined()) fail(path, "tensor '" + name + "' is undefined");
  std::vector<hsize_t> dims(tensor.shape().begin(), tensor.shape().end());
  H5Handle space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(dims.size()), dims.data(), nullptr),
                 H5Sclose);
  if (!space.ok()) fail(path, "cannot make the dataspace of '" + name + "' " + shape_str(tensor.shape()));
  if (H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0) fail(path, "duplicate tensor name '" + name + "'");
  H5Handle dataset(H5Dcreate2(location, name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Dclose);
  if (!dataset.ok()) fail(path, "cannot create dataset '" + name + "'");
  if (tensor.numel() > 0 &&
      H5Dwrite(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, tensor.data()) < 0)
    fail(path, "cannot write dataset '" + name + "'");
}

void write_string_attribute(const std::filesystem::path& path, hid_t location, const std::string& key,
                            const std::string& value) {
  // Fixed-length, NUL-terminated: h5py reads it as bytes/str and h5dump prints it verbatim.
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attribute(H5Acreate2(location, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
  if (!attribute.ok() || H5Awrite(attribute.get(), type.get(), value.c_str()) < 0)
    fail(path, "cannot write attribute '" + key + "'");
}

// A string attribute's value; nullopt for other tools' metadata (not a string, or a list of them), which is skipped.
std::optional<std::string> read_string_attribute(const std::filesystem::path& path, hid_t attribute,
                                                 const std::string& key) {
  H5Handle type(H5Aget_type(attribute), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
  H5Handle space(H5Aget_space(attribute), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return std::nullopt;
  if (H5Tis_variable_str(type.get()) > 0) {
    char* text = nullptr;
    H5Handle memtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memtype.get(), H5T_VARIABLE);
    // HDF5 converts no variable-length string between character sets: read h5py's UTF-8 strings as UTF-8.
    H5Tset_cset(memtype.get(), H5Tget_cset(type.get()));
    if (H5Aread(attribute, memtype.get(), &text) < 0) fail(path, "cannot read attribute '" + key + "'");
    std::string value = text ? text : "";
    H5Dvlen_reclaim(memtype.get(), space.get(), H5P_DEFAULT, &text);
    return value;
  }
  const size_t size = H5Tget_size(type.get());
  check_declared_size(path, "attribute '" + key + "'", {1}, size, false);
  std::string buffer(size, '\0');
  if (H5Aread(attribute, type.get(), buffer.data()) < 0) fail(path, "cannot read attribute '" + key + "'");
  return buffer.substr(0, buffer.find('\0'));
}

struct ListContext {
  std::vector<std::string> datasets;
  std::vector<std::string> groups;
};

herr_t list_entry(hid_t location, const char* name, const H5L_info_t*, void* data) {
  auto* context = static_cast<ListContext*>(data);
  H5O_info_t info;
  if (H5Oget_info_by_name(location, name, &info, H5P_DEFAULT) < 0) return -1;
  if (info.type == H5O_TYPE_DATASET) context->datasets.emplace_back(name);
  if (info.type == H5O_TYPE_GROUP) context->groups.emplace_back(name);
  return 0;
}

NamedTensors read_group(const std::filesystem::path& path, hid_t location) {
  ListContext listing;
  // Creation order is not tracked by default, so iterate by name; the caller matches tensors by name anyway.
  if (H5Literate(location, H5_INDEX_NAME, H5_ITER_INC, nullptr, list_entry, &listing) < 0)
    fail(path, "cannot list the datasets (truncated or corrupt file?)");
  NamedTensors out;
  for (const std::string& name : listing.datasets) out.emplace_back(name, read_dataset(path, location, name));
  return out;
}

}  // namespace

Tensor read_dataset(const std::filesystem::path& path, hid_t location, const std::string& name) {
  H5Handle dataset(H5Dopen2(location, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.ok()) fail(path, "cannot open dataset '" + name + "'");
  H5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(path, "cannot read the shape of '" + name + "'");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  H5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_FLOAT && H5Tget_class(type.get()) != H5T_INTEGER)
    fail(path, "dataset '" + name + "' is not numeric");
  check_declared_size(path, "dataset '" + name + "'", std::vector<uint64_t>(dims.begin(), dims.end()),
                      std::max<size_t>(H5Tget_size(type.get()), sizeof(float)));
  Tensor tensor(Shape(dims.begin(), dims.end()));
  // HDF5 converts float64 (h5py's default) and integers to float32 on read.
  if (tensor.numel() > 0 &&
      H5Dread(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, tensor.data()) < 0)
    fail(path, "cannot read dataset '" + name + "' (truncated or corrupt file?)");
  return tensor;
}

void save_weights(const std::filesystem::path& path, const WeightsFile& contents) {
  std::lock_guard<std::recursive_mutex> lock(datasets::hdf5_mutex());
  const datasets::QuietHdf5Errors quiet;  // our exceptions say what went wrong
  for (const auto& [name, tensor] : contents.tensors) check_name(path, name);
  for (const auto& [name, tensor] : contents.optimizer) check_name(path, name);
  write_atomically(path, [&](const std::filesystem::path& temp) {
    H5Handle file(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) fail(path, "cannot create " + temp.string());
    for (const auto& [name, tensor] : contents.tensors) write_dataset(path, file.get(), name, tensor);
    if (!contents.optimizer.empty()) {
      H5Handle group(H5Gcreate2(file.get(), kOptimizerGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      if (!group.ok()) fail(path, "cannot create the optimizer group");
      for (const auto& [name, tensor] : contents.optimizer) write_dataset(path, group.get(), name, tensor);
    }
    std::map<std::string, std::string> attributes = contents.attributes;
    attributes["format_version"] = kWeightsFormatVersion;
    for (const auto& [key, value] : attributes) write_string_attribute(path, file.get(), key, value);
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail(path, "cannot flush " + temp.string());
  });
}

WeightsFile read_weights(const std::filesystem::path& path) {
  std::lock_guard<std::recursive_mutex> lock(datasets::hdf5_mutex());
  const datasets::QuietHdf5Errors quiet;  // our exceptions say what went wrong
  if (!std::filesystem::exists(path)) fail(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file (corrupt or truncated?)");
  H5Handle file(datasets::open_hdf5_read_only(path.string()), H5Fclose);
  if (!file.ok()) fail(path, "cannot open as HDF5 (corrupt or truncated?)");
  WeightsFile out;
  out.tensors = read_group(path, file.get());
  if (H5Lexists(file.get(), kOptimizerGroup, H5P_DEFAULT) > 0) {
    H5Handle group(H5Gopen2(file.get(), kOptimizerGroup, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) fail(path, "cannot open the optimizer group");
    out.optimizer = read_group(path, group.get());
  }
  H5O_info_t info;
  if (H5Oget_info(file.get(), &info) < 0) fail(path, "cannot read the root group (corrupt file?)");
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    H5Handle attribute(H5Aopen_by_idx(file.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose);
    if (!attribute.ok()) fail(path, "cannot open attribute #" + std::to_string(i));
    const ssize_t length = H5Aget_name(attribute.get(), 0, nullptr);
    if (length < 0) fail(path, "cannot read the name of attribute #" + std::to_string(i));
    std::string key(static_cast<size_t>(length), '\0');
    H5Aget_name(attribute.get(), key.size() + 1, key.data());
    if (auto value = read_string_attribute(path, attribute.get(), key)) out.attributes[key] = std::move(*value);
  }
  return out;
}

void check_names_and_shapes(const std::vector<std::pair<std::string, Shape>>& expected, const NamedTensors& found,
                            const std::string& source) {
  std::map<std::string, Shape> found_shapes;
  for (const auto& [name, tensor] : found) found_shapes[name] = tensor.shape();
  std::vector<std::string> problems;
  std::set<std::string> expected_names;
  for (const auto& [name, shape] : expected) {
    expected_names.insert(name);
    auto it = found_shapes.find(name);
    if (it == found_shapes.end()) {
      problems.push_back("missing: " + name + " " + shape_str(shape));
    } else if (it->second != shape) {
      problems.push_back("wrong shape: " + name + " is " + shape_str(it->second) + ", expected " +
                         shape_str(shape));
    }
  }
  for (const auto& [name, tensor] : found)
    if (!expected_names.count(name)) problems.push_back("unexpected: " + name + " " + shape_str(tensor.shape()));
  if (problems.empty()) return;
  std::ostringstream message;
  message << source << ": " << problems.size() << " tensor(s) do not match the network:";
  for (const std::string& problem : problems) message << "\n  " << problem;
  throw WeightsMismatch(message.str(), std::move(problems));
}

void copy_into_parameters(const NamedTensors& tensors, const std::vector<NamedParameter>& params,
                          const std::string& source) {
  std::vector<std::pair<std::string, Shape>> expected;
  for (const auto& [name, param] : params) expected.emplace_back(name, param.shape());
  check_names_and_shapes(expected, tensors, source);
  std::map<std::string, const Tensor*> by_name;
  for (const auto& [name, tensor] : tensors) by_name[name] = &tensor;
  for (const auto& [name, param] : params) {
    const Tensor& from = *by_name.at(name);
    copy_into_parameter(param, from);
  }
}

void copy_into_parameter(const Variable& param, const Tensor& value) {
  Variable handle = param;  // shares the network's storage
  Tensor& target = handle.mutable_value();
  std::copy(value.data(), value.data() + value.numel(), target.data());
}

WeightsFile load_parameters(const std::filesystem::path& path, const std::vector<NamedParameter>& params) {
  WeightsFile contents = read_weights(path);
  copy_into_parameters(contents.tensors, params, path.string());
  return contents;
}

NamedTensors parameter_tensors(const std::vector<NamedParameter>& params) {
  NamedTensors out;
  for (const auto& [name, param] : params) out.emplace_back(name, param.value());
  return out;
}

}  // namespace train
}  // namespace affctx
