#include "datasets/mat_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include <matio.h>
#include <zlib.h>

#include "core/atomic_file.h"
#include "core/input_limits.h"
#include "datasets/hdf5_file.h"
#include "datasets/hdf5_lock.h"

namespace affctx::datasets {

namespace {

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;
using MatVar = std::unique_ptr<matvar_t, VarFreer>;

std::runtime_error mat_error(const std::string& path, const std::string& why) {
  return std::runtime_error("'" + path + "': " + why);
}

// Element i of a numeric matvar as double, whatever MATLAB class it was stored in.
template <typename T>
double element_as(const void* data, size_t i) {
  return static_cast<double>(static_cast<const T*>(data)[i]);
}
using ElementReader = double (*)(const void*, size_t);
ElementReader element_reader(matio_classes cls) {
  switch (cls) {
    case MAT_C_DOUBLE: return element_as<double>;
    case MAT_C_SINGLE: return element_as<float>;
    case MAT_C_INT8: return element_as<int8_t>;
    case MAT_C_UINT8: return element_as<uint8_t>;
    case MAT_C_INT16: return element_as<int16_t>;
    case MAT_C_UINT16: return element_as<uint16_t>;
    case MAT_C_INT32: return element_as<int32_t>;
    case MAT_C_UINT32: return element_as<uint32_t>;
    case MAT_C_INT64: return element_as<int64_t>;
    case MAT_C_UINT64: return element_as<uint64_t>;
    default: return nullptr;
  }
}

// Which of the two formats a .mat file is, from its 128-byte header: version 0x0100 at byte 124 is v5, 0x0200 is
// v7.3, whose HDF5 superblock follows the header at byte 512. Anything else is refused here: matio would try it as
// a v4 file and trust whatever sizes it reads.
MatVersion header_version(const std::string& path, const std::string& header) {
  if (header.size() < 128) throw mat_error(path, "not a MATLAB .mat file (shorter than its 128-byte header)");
  const unsigned char* h = reinterpret_cast<const unsigned char*>(header.data());
  const bool little_endian = h[126] == 'I' && h[127] == 'M', big_endian = h[126] == 'M' && h[127] == 'I';
  if (!little_endian && !big_endian) throw mat_error(path, "not a MATLAB v5 or v7.3 .mat file (no endian mark)");
  const int version = little_endian ? h[124] | (h[125] << 8) : (h[124] << 8) | h[125];
  if (version == 0x0100) return MatVersion::kV5;
  static const std::string kHdf5Signature("\x89HDF\r\n\x1a\n", 8);
  if (version == 0x0200 && header.size() >= 520 && header.compare(512, 8, kHdf5Signature) == 0)
    return MatVersion::kV73;
  throw mat_error(path, "not a MATLAB v5 or v7.3 .mat file (header version " + std::to_string(version) +
                            (version == 0x0200 ? ", but no HDF5 data after the header)" : ")"));
}

// A v5 data element's tag: 8 bytes (type, byte count), or 4 in the "small element" form (byte count in the upper
// half of the first word, at most 4 bytes of data).
struct ElementTag {
  uint32_t type = 0, bytes = 0;
  size_t header = 8;  // bytes the tag itself takes
};

// Reads the 32-bit word at `at` of a v5 file in the file's byte order.
uint32_t word(const std::string& b, size_t at, bool swap) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return swap ? __builtin_bswap32(v) : v;
}

std::optional<ElementTag> element_tag(const std::string& b, size_t at, bool swap) {
  if (at + 8 > b.size()) return std::nullopt;
  const uint32_t first = word(b, at, swap);
  if (first >> 16) return ElementTag{first & 0xFFFF, first >> 16, 4};
  return ElementTag{first, word(b, at + 4, swap), 8};
}

// Checks one variable's header (the miMATRIX element at `element`): at most 32 dimensions and a 4 KB name.
void check_v5_variable(const std::string& path, const std::string& element, bool swap) {
  const std::optional<ElementTag> matrix = element_tag(element, 0, swap);
  if (!matrix || matrix->type != 14) return;  // not an array: matio says what it is
  // Array flags, then the dimensions, then the name, each element padded to 8 bytes.
  const auto next = [](const ElementTag& t, size_t at) {
    return at + (t.header == 4 ? 8 : 8 + (static_cast<size_t>(t.bytes) + 7) / 8 * 8);
  };
  const std::optional<ElementTag> flags = element_tag(element, 8, swap);
  if (!flags) return;
  const size_t dims_at = next(*flags, 8);
  const std::optional<ElementTag> dims = element_tag(element, dims_at, swap);
  if (!dims) return;
  constexpr uint32_t kMaxDimensionBytes = 32 * 8, kMaxNameBytes = 4096;
  if (dims->bytes > kMaxDimensionBytes)
    throw mat_error(path, "a variable's header declares " + std::to_string(dims->bytes) +
                              " bytes of dimensions (corrupt?)");
  const std::optional<ElementTag> name = element_tag(element, next(*dims, dims_at), swap);
  if (name && name->bytes > kMaxNameBytes)
    throw mat_error(path, "a variable's header declares a name of " + std::to_string(name->bytes) +
                              " bytes (corrupt?)");
}

// Checks every variable's header of a v5 file before matio reads them: matio allocates what a header's dimension
// and name lengths say (gigabytes, for a damaged file of a few hundred bytes) before it finds that the file does
// not hold them. A compressed variable's header is inflated here (its first bytes only) to be checked.
void check_v5_headers(const std::string& path, const std::string& file) {
  const bool swap = file.size() >= 128 && file[126] == 'M' && file[127] == 'I';
  for (size_t at = 128; at + 8 <= file.size();) {
    const std::optional<ElementTag> top = element_tag(file, at, swap);
    if (!top || top->header != 8) return;  // matio reports the damage
    // A variable that claims more than the file holds is checked on what it holds (matio reads that much too).
    const size_t bytes = std::min<size_t>(top->bytes, file.size() - at - 8);
    if (top->type == 15) {  // miCOMPRESSED: a zlib stream holding the miMATRIX element
      std::string inflated(512, '\0');
      z_stream z{};
      if (inflateInit(&z) != Z_OK) return;
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(file.data() + at + 8));
      z.avail_in = static_cast<uInt>(bytes);
      z.next_out = reinterpret_cast<Bytef*>(inflated.data());
      z.avail_out = static_cast<uInt>(inflated.size());
      inflate(&z, Z_SYNC_FLUSH);
      inflated.resize(inflated.size() - z.avail_out);
      inflateEnd(&z);
      check_v5_variable(path, inflated, swap);
      at += 8 + bytes;
    } else {
      check_v5_variable(path, file.substr(at, std::min<size_t>(file.size() - at, 4096)), swap);
      at += 8 + (bytes + 7) / 8 * 8;
    }
  }
}

// gt_label as either reader found it: MATLAB's elements in column-major order (element (r, c, k) at
// r + c*dims[0] + k*dims[0]*dims[1]), their class, and MATLAB's dimensions.
struct LabelArray {
  const void* data = nullptr;
  size_t nbytes = 0;
  matio_classes cls = MAT_C_EMPTY;
  std::vector<size_t> dims;
};

// A v7.3 file is HDF5 after its 512-byte header. A variable is a dataset whose dimensions are MATLAB's reversed
// (HDF5 is row-major), so its bytes are MATLAB's column-major elements as they stand. Read here rather than by
// matio, through datasets/hdf5_file.h's driver: matio opens the file with HDF5's standard driver, which crashes on
// some damaged files. `storage` receives the elements: uint8 as stored, any other numeric class as double.
LabelArray read_v73_label(const std::string& path, std::vector<unsigned char>& storage) {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  const QuietHdf5Errors quiet;  // the errors below name the file
  const H5Handle file(open_hdf5_read_only(path), H5Fclose);
  if (!file.ok()) throw mat_error(path, "cannot open as a MATLAB v7.3 .mat file (its HDF5 part is corrupt)");
  H5O_info_t info;
  if (H5Lexists(file.get(), kGtLabelVariable, H5P_DEFAULT) <= 0 ||
      H5Oget_info_by_name(file.get(), kGtLabelVariable, &info, H5P_DEFAULT) < 0)
    throw mat_error(path, std::string("has no variable '") + kGtLabelVariable + "'");
  // A struct, cell or sparse array is a group or holds references; a complex one is a compound type.
  if (info.type != H5O_TYPE_DATASET) throw mat_error(path, "gt_label is not a numeric array (a struct, cell or sparse)");
  const H5Handle dataset(H5Dopen2(file.get(), kGtLabelVariable, H5P_DEFAULT), H5Dclose);
  if (!dataset.ok()) throw mat_error(path, "cannot read gt_label's header (corrupt?)");
  static const std::set<std::string> kNumericClasses = {"double", "single", "int8",   "uint8",  "int16",  "uint16",
                                                         "int32",  "uint32", "int64", "uint64", "logical", ""};
  // The class MATLAB saved the variable from ("double", "uint8", "char", "cell", ...); absent for other writers.
  const std::string cls = read_string_attribute(dataset.get(), "MATLAB_class", 64);
  if (!kNumericClasses.count(cls)) throw mat_error(path, "gt_label is not a numeric array (MATLAB class " + cls + ")");
  const H5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  const H5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  if (!type.ok() || !space.ok()) throw mat_error(path, "cannot read gt_label's header (corrupt?)");
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class == H5T_COMPOUND) throw mat_error(path, "gt_label is complex or sparse");
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) throw mat_error(path, "gt_label is not a numeric array");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 32) throw mat_error(path, "gt_label has no dimensions");
  std::vector<hsize_t> hdf5_dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), hdf5_dims.data(), nullptr);
  const size_t stored_size = std::max<size_t>(H5Tget_size(type.get()), 1);
  check_declared_size(path, "gt_label", std::vector<uint64_t>(hdf5_dims.begin(), hdf5_dims.end()), stored_size);

  LabelArray array;
  array.dims.assign(hdf5_dims.rbegin(), hdf5_dims.rend());
  size_t count = 1;
  for (const hsize_t d : hdf5_dims) count *= static_cast<size_t>(d);
  const bool as_uint8 = type_class == H5T_INTEGER && stored_size == 1 && H5Tget_sign(type.get()) == H5T_SGN_NONE;
  array.cls = as_uint8 ? MAT_C_UINT8 : MAT_C_DOUBLE;
  array.nbytes = count * (as_uint8 ? 1 : sizeof(double));
  storage.resize(array.nbytes);
  // HDF5 converts any integer or float class to double exactly (64-bit integers above 2^53 excepted, and those
  // are far outside the labels' range, which the caller checks).
  if (count > 0 && H5Dread(dataset.get(), as_uint8 ? H5T_NATIVE_UINT8 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                           H5P_DEFAULT, storage.data()) < 0)
    throw mat_error(path, "cannot read gt_label's data (truncated or corrupt?)");
  array.data = storage.data();
  return array;
}

// Reads gt_label as `planes` CV_8U rows x cols maps. Values must be integers in [0, max_value].
std::vector<cv::Mat> read_gt_label(const std::string& path, int rows, int cols, int planes, int max_value) {
  std::string bytes;  // read once: the header checks below look at the file before matio or HDF5 reads it
  try {
    bytes = read_file_bytes(path, "the .mat file");
  } catch (const std::runtime_error&) {
    throw mat_error(path, "cannot open as a MATLAB .mat file (missing or unreadable)");
  }
  std::vector<unsigned char> v73_storage;
  LabelArray array;
  MatFile mat;
  MatVar var;
  if (header_version(path, bytes) == MatVersion::kV73) {
    array = read_v73_label(path, v73_storage);
  } else {
    check_v5_headers(path, bytes);
    mat.reset(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
    if (!mat) throw mat_error(path, "cannot open as a MATLAB .mat file (missing or corrupt)");
    {
      // The header first: what it declares must fit in the file before matio allocates it.
      const MatVar info(Mat_VarReadInfo(mat.get(), kGtLabelVariable));
      if (!info) throw mat_error(path, std::string("has no variable '") + kGtLabelVariable + "'");
      if (info->rank < 1 || !info->dims) throw mat_error(path, "gt_label has no dimensions");
      check_declared_size(path, "gt_label", std::vector<uint64_t>(info->dims, info->dims + info->rank),
                          std::max<size_t>(Mat_SizeOfClass(info->class_type), 1));
    }
    var.reset(Mat_VarRead(mat.get(), kGtLabelVariable));
    if (!var) throw mat_error(path, std::string("has no variable '") + kGtLabelVariable + "'");
    if (var->isComplex || var->class_type == MAT_C_SPARSE) throw mat_error(path, "gt_label is complex or sparse");
    if (var->rank < 1 || !var->dims) throw mat_error(path, "gt_label has no dimensions");
    array = LabelArray{var->data, var->nbytes, var->class_type, std::vector<size_t>(var->dims, var->dims + var->rank)};
  }
  const ElementReader read = element_reader(array.cls);
  if (!read || !array.data) throw mat_error(path, "gt_label is not a numeric array");

  const std::vector<size_t>& dims = array.dims;
  const int rank = static_cast<int>(dims.size());
  const bool rank_ok = planes == 1 ? rank == 2 : (rank == 3 && dims[2] == static_cast<size_t>(planes));
  const int file_rows = static_cast<int>(dims[0]);
  const int file_cols = rank >= 2 ? static_cast<int>(dims[1]) : 1;
  if (!rank_ok || (rows > 0 && file_rows != rows) || (cols > 0 && file_cols != cols)) {
    std::string got;
    for (int d = 0; d < rank; ++d) got += (d ? "x" : "") + std::to_string(dims[d]);
    const std::string want = (rows > 0 ? std::to_string(rows) : std::string("H")) + "x" +
                             (cols > 0 ? std::to_string(cols) : std::string("W")) +
                             (planes > 1 ? "x" + std::to_string(planes) : std::string());
    throw mat_error(path, "gt_label is " + got + ", expected " + want);
  }

  std::vector<cv::Mat> maps(planes);
  const size_t plane_size = static_cast<size_t>(file_rows) * file_cols;
  if (dims[0] > INT32_MAX || (rank >= 2 && dims[1] > INT32_MAX) ||
      array.nbytes < plane_size * planes * Mat_SizeOfClass(array.cls))
    throw mat_error(path, "gt_label's data does not match its dimensions (corrupt?)");
  if (array.cls == MAT_C_UINT8) {
    // The common case, fast: a transpose per plane and one range check.
    for (int k = 0; k < planes; ++k) {
      const cv::Mat column_major(file_cols, file_rows, CV_8U,
                                 const_cast<uint8_t*>(static_cast<const uint8_t*>(array.data)) + k * plane_size);
      cv::transpose(column_major, maps[k]);
      double max_found = 0;
      cv::Point where;
      cv::minMaxLoc(maps[k], nullptr, &max_found, nullptr, &where);
      if (max_found > max_value) {
        throw mat_error(path, "gt_label(" + std::to_string(where.y + 1) + "," + std::to_string(where.x + 1) +
                                  (planes > 1 ? "," + std::to_string(k + 1) : std::string()) + ") = " +
                                  std::to_string(static_cast<int>(max_found)) + " is not an integer in 0.." +
                                  std::to_string(max_value));
      }
    }
    return maps;
  }
  for (int k = 0; k < planes; ++k) {
    maps[k].create(file_rows, file_cols, CV_8U);
    for (int c = 0; c < file_cols; ++c) {
      for (int r = 0; r < file_rows; ++r) {
        const double v = read(array.data, static_cast<size_t>(r) + static_cast<size_t>(c) * file_rows + k * plane_size);
        if (!(v >= 0 && v <= max_value) || v != std::floor(v)) {
          throw mat_error(path, "gt_label(" + std::to_string(r + 1) + "," + std::to_string(c + 1) +
                                    (planes > 1 ? "," + std::to_string(k + 1) : std::string()) + ") = " +
                                    std::to_string(v) + " is not an integer in 0.." + std::to_string(max_value));
        }
        maps[k].at<uint8_t>(r, c) = static_cast<uint8_t>(v);
      }
    }
  }
  return maps;
}

void write_gt_label(const std::string& path, const std::vector<cv::Mat>& maps, bool as_3d, MatVersion version) {
  if (maps.empty()) throw mat_error(path, "nothing to write");
  const int rows = maps[0].rows, cols = maps[0].cols;
  for (const auto& m : maps) {
    if (m.type() != CV_8U || m.rows != rows || m.cols != cols)
      throw mat_error(path, "gt_label maps must all be CV_8U of one size");
  }
  // Column-major: transpose each plane into MATLAB's order.
  const size_t plane_size = static_cast<size_t>(rows) * cols;
  std::vector<uint8_t> data(plane_size * maps.size());
  for (size_t k = 0; k < maps.size(); ++k) {
    for (int r = 0; r < rows; ++r) {
      const uint8_t* row = maps[k].ptr<uint8_t>(r);
      for (int c = 0; c < cols; ++c) data[k * plane_size + static_cast<size_t>(c) * rows + r] = row[c];
    }
  }
  size_t dims[3] = {static_cast<size_t>(rows), static_cast<size_t>(cols), maps.size()};
  write_atomically(path, [&](const std::string& temp) {
    std::unique_lock<std::recursive_mutex> lock(hdf5_mutex(), std::defer_lock);
    if (version == MatVersion::kV73) lock.lock();
    // A fixed header text: matio's default stamps the creation time, which would make two runs differ.
    MatFile mat(Mat_CreateVer(temp.c_str(), "MATLAB 5.0 MAT-file, Platform: affctx",
                              version == MatVersion::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5));
    if (!mat) throw mat_error(path, "cannot create the .mat file");
    MatVar var(Mat_VarCreate(kGtLabelVariable, MAT_C_UINT8, MAT_T_UINT8, as_3d ? 3 : 2, dims, data.data(),
                             MAT_F_DONT_COPY_DATA));
    if (!var || Mat_VarWrite(mat.get(), var.get(), MAT_COMPRESSION_ZLIB) != 0)
      throw mat_error(path, "cannot write gt_label");
    var.reset();
    mat.reset();  // closes (and flushes) before the rename
  });
}

}  // namespace

cv::Mat read_label_mat(const std::string& path, int rows, int cols) {
  return read_gt_label(path, rows, cols, 1, 7)[0];
}

std::vector<cv::Mat> read_rank_mat(const std::string& path, int rows, int cols) {
  return read_gt_label(path, rows, cols, 7, 255);
}

void write_label_mat(const std::string& path, const cv::Mat& label, MatVersion version) {
  write_gt_label(path, {label}, false, version);
}

void write_rank_mat(const std::string& path, const std::vector<cv::Mat>& ranks, MatVersion version) {
  if (ranks.size() != 7) throw mat_error(path, "label_rank needs 7 maps, got " + std::to_string(ranks.size()));
  write_gt_label(path, ranks, true, version);
}

}  // namespace affctx::datasets
