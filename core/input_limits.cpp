#include "core/input_limits.h"

#include <limits>
#include <stdexcept>

namespace affctx {

uint64_t max_decodable_bytes(uint64_t file_bytes) {
  constexpr uint64_t kRatio = 1032, kSlack = uint64_t{1} << 20;
  return file_bytes > (std::numeric_limits<uint64_t>::max() - kSlack) / kRatio ? std::numeric_limits<uint64_t>::max()
                                                                               : file_bytes * kRatio + kSlack;
}

uint64_t check_declared_size(const std::filesystem::path& file, const std::string& what,
                             const std::vector<uint64_t>& dims, uint64_t element_bytes, bool compressible) {
  std::error_code error;
  const uint64_t file_bytes = std::filesystem::file_size(file, error);
  if (error) throw std::runtime_error(file.string() + ": cannot read the file's size (" + error.message() + ")");
  const uint64_t limit = compressible ? max_decodable_bytes(file_bytes) : file_bytes;
  std::string shape;
  for (size_t i = 0; i < dims.size(); ++i) shape += (i ? "x" : "") + std::to_string(dims[i]);
  if (dims.empty()) shape = "1";
  bool empty = false;
  for (const uint64_t d : dims) empty = empty || d == 0;
  uint64_t bytes = element_bytes;
  bool fits = true;
  for (const uint64_t d : dims) {
    // An empty array holds nothing, but loops still run over its other dimensions: their product must be one the
    // file could hold (a header's 2^40 x 0 would otherwise pass).
    const uint64_t factor = d == 0 ? 1 : d;
    if (bytes > limit / factor) {
      fits = false;
      break;
    }
    bytes *= factor;
  }
  if (fits && empty) return 0;
  if (!fits || bytes > limit) {
    throw std::runtime_error(file.string() + ": " + what + " declares " + shape + " values of " +
                             std::to_string(element_bytes) + " bytes, more than a file of " +
                             std::to_string(file_bytes) + " bytes can hold (corrupt?)");
  }
  return bytes;
}

}  // namespace affctx
