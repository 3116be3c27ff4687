// Named tensors in HDF5, the format the evaluator and the arm module read:
//   /<name>             one float32 dataset per parameter, named exactly like "backbone.conv3_1.weight" (dots stay
//                       in the name; no groups are made from them), shape as in the tensor
//   /optimizer/<name>   optional optimizer state (momentum buffers), same layout
//   root attributes     optional string metadata (iteration, RNG states, resolved config, format version)
// Readable by h5py and h5dump. Files are written to a temporary file in the same folder and renamed into place.
#pragma once

#include <H5Ipublic.h>  // hid_t

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "layers/module.h"

namespace affctx {
namespace train {

using NamedTensors = std::vector<std::pair<std::string, Tensor>>;

struct WeightsFile {
  NamedTensors tensors;
  NamedTensors optimizer;
  std::map<std::string, std::string> attributes;
};

// The version written into the "format_version" attribute.
inline constexpr const char* kWeightsFormatVersion = "1";

// Thrown when a file's tensors do not match what the caller expects; what() lists every mismatch by name.
class WeightsMismatch : public std::runtime_error {
 public:
  WeightsMismatch(const std::string& what, std::vector<std::string> problems)
      : std::runtime_error(what), problems_(std::move(problems)) {}
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// Writes `contents` to `path` atomically (adds format_version). Names must be non-empty, unique and free of '/'.
// Throws std::runtime_error naming the file; the previous file at `path`, if any, is then left intact.
void save_weights(const std::filesystem::path& path, const WeightsFile& contents);

// Reads every dataset at the root, the optimizer group (if present) and the string attributes. A missing, corrupt,
// truncated or non-HDF5 file throws std::runtime_error naming the file.
WeightsFile read_weights(const std::filesystem::path& path);

// Checks `found` against the names and shapes of `expected` and throws WeightsMismatch listing every missing,
// unexpected and wrong-shaped tensor at once; `source` (a file name) starts the message.
void check_names_and_shapes(const std::vector<std::pair<std::string, Shape>>& expected, const NamedTensors& found,
                            const std::string& source);

// Checks `tensors` against `params` (every name and shape, all mismatches reported at once, `source` naming where
// they came from) and copies them into the parameters in place.
void copy_into_parameters(const NamedTensors& tensors, const std::vector<NamedParameter>& params,
                          const std::string& source);
// One tensor into one parameter in place (the network's handles stay valid); the shapes must agree (the caller's check).
void copy_into_parameter(const Variable& param, const Tensor& value);
// A numeric dataset `name` under an open HDF5 location, as float32; throws std::runtime_error naming `path`.
Tensor read_dataset(const std::filesystem::path& path, hid_t location, const std::string& name);
// Reads `path` and copies its tensors into `params` (in place: handles held by the network stay valid), after
// checking every name and shape. Returns the whole file (optimizer state and attributes included).
WeightsFile load_parameters(const std::filesystem::path& path, const std::vector<NamedParameter>& params);

// The parameters' current values as named tensors (sharing storage), ready for save_weights.
NamedTensors parameter_tensors(const std::vector<NamedParameter>& params);

}  // namespace train
}  // namespace affctx
