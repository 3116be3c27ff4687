// HDF5 weights: layout (checked with the raw HDF5 API, as h5py would see it), round trip, mismatch reports,
// corrupt files, atomic writes.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/resource.h>

#include "tests/train/temp_dir.h"
#include "model/weights_io.h"

namespace affctx {
namespace train {
namespace {

Tensor iota(const Shape& shape, float start = 0.0f) {
  Tensor t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = start + static_cast<float>(i);
  return t;
}

WeightsFile sample() {
  WeightsFile w;
  w.tensors = {{"backbone.conv3_1.weight", iota({4, 3, 3, 3})}, {"head.bias", iota({4}, 10.0f)},
               {"scale", Tensor::scalar(2.5f)}};
  w.optimizer = {{"backbone.conv3_1.weight", iota({4, 3, 3, 3}, -1.0f)}};
  w.attributes = {{"iteration", "1200"}, {"config", "solver:\n  lr: 0.001\n"}};
  return w;
}

TEST(WeightsIo, DatasetsSitAtTheRootNamedWithDotsAsFloat32) {
  TempDir dir;
  save_weights(dir / "w.h5", sample());
  hid_t file = H5Fopen((dir / "w.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_GT(H5Lexists(file, "backbone.conv3_1.weight", H5P_DEFAULT), 0);
  EXPECT_LE(H5Lexists(file, "backbone", H5P_DEFAULT), 0);  // no groups made from dots
  hid_t dataset = H5Dopen2(file, "backbone.conv3_1.weight", H5P_DEFAULT);
  hid_t type = H5Dget_type(dataset);
  EXPECT_GT(H5Tequal(type, H5T_IEEE_F32LE), 0);
  hid_t space = H5Dget_space(dataset);
  hsize_t dims[4] = {0, 0, 0, 0};
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 4);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 4u);
  EXPECT_EQ(dims[3], 3u);
  EXPECT_GT(H5Lexists(file, "optimizer", H5P_DEFAULT), 0);
  EXPECT_GT(H5Aexists(file, "format_version"), 0);
  H5Sclose(space);
  H5Tclose(type);
  H5Dclose(dataset);
  H5Fclose(file);
}

TEST(WeightsIo, RoundTripKeepsValuesShapesStateAndAttributes) {
  TempDir dir;
  save_weights(dir / "w.h5", sample());
  const WeightsFile back = read_weights(dir / "w.h5");
  ASSERT_EQ(back.tensors.size(), 3u);
  for (const auto& entry : sample().tensors) {
    const std::string& name = entry.first;
    const Tensor& tensor = entry.second;
    auto it = std::find_if(back.tensors.begin(), back.tensors.end(), [&](const auto& e) { return e.first == name; });
    ASSERT_NE(it, back.tensors.end()) << name;
    ASSERT_EQ(it->second.shape(), tensor.shape()) << name;
    for (int64_t i = 0; i < tensor.numel(); ++i) ASSERT_EQ(it->second[i], tensor[i]) << name;
  }
  ASSERT_EQ(back.optimizer.size(), 1u);
  EXPECT_EQ(back.optimizer[0].second[5], 4.0f);
  EXPECT_EQ(back.attributes.at("iteration"), "1200");
  EXPECT_EQ(back.attributes.at("config"), "solver:\n  lr: 0.001\n");
  EXPECT_EQ(back.attributes.at("format_version"), kWeightsFormatVersion);
}

TEST(WeightsIo, LoadParametersCopiesInPlace) {
  TempDir dir;
  save_weights(dir / "w.h5", WeightsFile{{{"a.weight", iota({2, 2}, 7.0f)}}, {}, {}});
  Variable a(Tensor({2, 2}), true);
  const float* storage = a.value().data();
  load_parameters(dir / "w.h5", {{"a.weight", a}});
  EXPECT_EQ(a.value().data(), storage);
  EXPECT_EQ(a.value()[3], 10.0f);
}

TEST(WeightsIo, EveryMismatchIsReportedAtOnceByName) {
  TempDir dir;
  save_weights(dir / "w.h5", sample());
  Variable conv(Tensor({4, 3, 5, 5}), true), missing(Tensor({7}), true), bias(Tensor({4}), true);
  try {
    load_parameters(dir / "w.h5", {{"backbone.conv3_1.weight", conv}, {"head.bias", bias}, {"head.weight", missing}});
    FAIL() << "expected a mismatch";
  } catch (const WeightsMismatch& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.problems().size(), 3u) << message;
    EXPECT_NE(message.find("w.h5"), std::string::npos) << message;
    EXPECT_NE(message.find("wrong shape: backbone.conv3_1.weight is [4,3,3,3], expected [4,3,5,5]"),
              std::string::npos) << message;
    EXPECT_NE(message.find("missing: head.weight"), std::string::npos) << message;
    EXPECT_NE(message.find("unexpected: scale"), std::string::npos) << message;
  }
  EXPECT_EQ(bias.value()[0], 0.0f);  // nothing is loaded when anything mismatches
}

TEST(WeightsIo, CorruptMissingAndTruncatedFilesNameTheFile) {
  TempDir dir;
  write_text(dir / "garbage.h5", "this is not an HDF5 file at all");
  EXPECT_NE(error_of<std::runtime_error>([&] { read_weights(dir / "garbage.h5"); }).find("garbage.h5"),
            std::string::npos);
  EXPECT_NE(error_of<std::runtime_error>([&] { read_weights(dir / "absent.h5"); }).find("absent.h5"),
            std::string::npos);
  save_weights(dir / "full.h5", sample());
  const std::string bytes = read_text(dir / "full.h5");
  write_text(dir / "cut.h5", bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(error_of<std::runtime_error>([&] { read_weights(dir / "cut.h5"); }).find("cut.h5"), std::string::npos);
}

// A chunked dataset that declares 100000 x 100000 floats (40 GB) and is never written: the file stays a few KB.
TEST(WeightsIo, ADatasetDeclaringMoreThanTheFileCanHoldIsRefusedBeforeAllocating) {
  TempDir dir;
  const std::filesystem::path path = dir / "huge.h5";
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {100000, 100000}, chunk[2] = {64, 64};
  hid_t space = H5Screate_simple(2, dims, nullptr);
  hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(properties, 2, chunk);
  hid_t dataset = H5Dcreate2(file, "backbone.conv1_1.weight", H5T_IEEE_F32LE, space, H5P_DEFAULT, properties,
                             H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  H5Dclose(dataset), H5Pclose(properties), H5Sclose(space), H5Fclose(file);
  try {
    read_weights(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("declares 100000x100000 values"), std::string::npos) << what;
  }
}

// A 70-byte file whose superblock points at a driver-information block declaring 4 GB (a damaged 32-bit size field;
// found by fuzzing). HDF5 reserves that much before it reads the block; the read, past the file's end, is refused:
// an error naming the file, with none of the 4 GB touched (HDF5's sec2 driver fills such reads with zeros).
TEST(WeightsIo, ASuperblockDeclaringGigabytesIsAnErrorWithoutTouchingThem) {
  static const unsigned char kFile[] = {
      0x89, 0x48, 0x44, 0x46, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x08, 0x00, 0xfe, 0xff,
      0xef, 0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x09, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x09, 0x00, 0x00, 0x2d};
  TempDir dir;
  const std::filesystem::path path = dir / "superblock.h5";
  write_text(path, std::string(reinterpret_cast<const char*>(kFile), sizeof kFile));
  struct rusage before, after;
  getrusage(RUSAGE_SELF, &before);
  EXPECT_NE(error_of<std::runtime_error>([&] { read_weights(path); }).find(path.string()), std::string::npos);
  getrusage(RUSAGE_SELF, &after);
  const long grown_mb = (after.ru_maxrss - before.ru_maxrss) / 1024;  // peak resident size, in KB
  EXPECT_LT(grown_mb, 1024) << "the peak resident size grew by " << grown_mb << " MB";
}

// Other tools' metadata (a Keras file's layer_names: a list of fixed-length strings) is not ours: skipped, and
// never read into a buffer sized for one string.
TEST(WeightsIo, StringListAttributesAreSkippedNotReadIntoOneString) {
  TempDir dir;
  const std::filesystem::path path = dir / "w.h5";
  save_weights(path, sample());
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 16);
  const hsize_t n = 8;
  hid_t space = H5Screate_simple(1, &n, nullptr);
  const std::string names(16 * n, 'x');
  hid_t attribute = H5Acreate2(file, "layer_names", type, space, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(H5Awrite(attribute, type, names.data()), 0);
  H5Aclose(attribute), H5Sclose(space), H5Tclose(type), H5Fclose(file);
  const WeightsFile read = read_weights(path);
  EXPECT_EQ(read.attributes.count("layer_names"), 0u);
  EXPECT_EQ(read.attributes.at("iteration"), "1200");
  EXPECT_EQ(read.tensors.size(), 3u);
}

TEST(WeightsIo, FailedWriteLeavesTheOldFileAndNoTempFile) {
  TempDir dir;
  save_weights(dir / "w.h5", sample());
  const std::string before = read_text(dir / "w.h5");
  // The duplicate is only found while writing, after the temp file has been created and partly filled.
  WeightsFile bad{{{"a", iota({3})}, {"a", iota({3})}}, {}, {}};
  const std::string message = error_of<std::runtime_error>([&] { save_weights(dir / "w.h5", bad); });
  EXPECT_NE(message.find("duplicate"), std::string::npos) << message;
  EXPECT_EQ(read_text(dir / "w.h5"), before);
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "w.h5");
  }
  EXPECT_EQ(entries, 1);
  EXPECT_THROW(save_weights(dir / "x.h5", WeightsFile{{{"a/b", iota({1})}}, {}, {}}), std::runtime_error);
}

}  // namespace
}  // namespace train
}  // namespace affctx
