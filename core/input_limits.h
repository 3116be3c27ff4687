// The sizes a file's header declares, checked before anything is allocated for them (docs/design/hardening.md): a
// corrupt or hostile length field must be an error naming the file, never a request for gigabytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace affctx {

// The most bytes a file of `file_bytes` can decode to: deflate (zlib: .mat v7, HDF5's gzip filter, PNG) packs at
// most 1032 bytes into one; 1 MiB more for headers and fill values.
uint64_t max_decodable_bytes(uint64_t file_bytes);

// dims[0] x dims[1] x ... x element_bytes. Throws std::runtime_error "<file>: <what> declares <d0>x<d1>... of N-byte
// values, more than a file of M bytes can hold (corrupt?)" when that overflows or exceeds the file's
// max_decodable_bytes, or when the file's size cannot be read. An empty array (a dimension 0) gives 0 bytes, but
// the product of its other dimensions must still fit: loops run over them. `compressible` false: the data is stored as it is
// (an HDF5 attribute, a protobuf field), so it must fit in the file itself.
uint64_t check_declared_size(const std::filesystem::path& file, const std::string& what,
                             const std::vector<uint64_t>& dims, uint64_t element_bytes, bool compressible = true);

}  // namespace affctx
