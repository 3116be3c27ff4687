#include "datasets/mat_io.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include <matio.h>

#include "core/atomic_file.h"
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

// Whether a .mat file is v7.3 (HDF5 inside): its 128-byte header carries version 0x0200 at byte 124, v5 has
// 0x0100. Anything unreadable counts as v7.3, so the caller takes the HDF5 lock and lets matio report the error.
bool is_v73_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char header[128];
  if (!in.read(reinterpret_cast<char*>(header), sizeof(header))) return true;
  const bool little_endian = header[126] == 'I' && header[127] == 'M';
  const int version = little_endian ? header[124] | (header[125] << 8) : (header[124] << 8) | header[125];
  return version != 0x0100;
}

// Reads gt_label as `planes` CV_8U rows x cols maps from MATLAB's column-major layout: element (r, c, k) sits at
// r + c*rows + k*rows*cols. Values must be integers in [0, max_value].
std::vector<cv::Mat> read_gt_label(const std::string& path, int rows, int cols, int planes, int max_value) {
  // matio goes through the (not thread-safe) HDF5 library for a v7.3 file; v5 files are read in parallel.
  std::unique_lock<std::recursive_mutex> lock(hdf5_mutex(), std::defer_lock);
  if (is_v73_file(path)) lock.lock();
  MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw mat_error(path, "cannot open as a MATLAB .mat file (missing or corrupt)");
  MatVar var(Mat_VarRead(mat.get(), kGtLabelVariable));
  if (!var) throw mat_error(path, std::string("has no variable '") + kGtLabelVariable + "'");
  if (var->isComplex || var->class_type == MAT_C_SPARSE) throw mat_error(path, "gt_label is complex or sparse");
  const ElementReader read = element_reader(var->class_type);
  if (!read || !var->data) throw mat_error(path, "gt_label is not a numeric array");

  const int rank = var->rank;
  const bool rank_ok = planes == 1 ? rank == 2 : (rank == 3 && static_cast<int>(var->dims[2]) == planes);
  const int file_rows = static_cast<int>(var->dims[0]);
  const int file_cols = rank >= 2 ? static_cast<int>(var->dims[1]) : 1;
  if (!rank_ok || (rows > 0 && file_rows != rows) || (cols > 0 && file_cols != cols)) {
    std::string got;
    for (int d = 0; d < rank; ++d) got += (d ? "x" : "") + std::to_string(var->dims[d]);
    const std::string want = (rows > 0 ? std::to_string(rows) : std::string("H")) + "x" +
                             (cols > 0 ? std::to_string(cols) : std::string("W")) +
                             (planes > 1 ? "x" + std::to_string(planes) : std::string());
    throw mat_error(path, "gt_label is " + got + ", expected " + want);
  }

  std::vector<cv::Mat> maps(planes);
  const size_t plane_size = static_cast<size_t>(file_rows) * file_cols;
  if (var->class_type == MAT_C_UINT8) {
    // The common case, fast: a transpose per plane and one range check.
    for (int k = 0; k < planes; ++k) {
      const cv::Mat column_major(file_cols, file_rows, CV_8U, static_cast<uint8_t*>(var->data) + k * plane_size);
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
        const double v = read(var->data, static_cast<size_t>(r) + static_cast<size_t>(c) * file_rows + k * plane_size);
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
