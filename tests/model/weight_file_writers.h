// Writing weight files in the layouts other tools give them (Caffe's blobs, h5py's lists of names, datasets in
// subgroups), for the tests of the readers and for the fuzz corpus (tests/fuzz/make_corpus.cpp).
#pragma once

#include <H5Cpp.h>

#include <algorithm>
#include <string>
#include <vector>

#include "autograd/tensor.h"
#include "model/proto/caffe_weights.pb.h"

namespace affctx::testing {

// h5py's layout of a list of names: a 1-D array of fixed-length, NUL-padded strings.
inline void write_names(H5::H5Object& where, const std::string& key, const std::vector<std::string>& names) {
  if (names.empty()) {  // Keras: np.asarray([]) is an empty float64 array
    const hsize_t zero = 0;
    H5::DataSpace space(1, &zero);
    where.createAttribute(key, H5::PredType::IEEE_F64LE, space);
    return;
  }
  size_t len = 1;
  for (const std::string& n : names) len = std::max(len, n.size());
  H5::StrType type(H5::PredType::C_S1, len);
  type.setStrpad(H5T_STR_NULLPAD);
  std::vector<char> buffer(names.size() * len, '\0');
  for (size_t i = 0; i < names.size(); ++i) std::copy(names[i].begin(), names[i].end(), buffer.begin() + i * len);
  const hsize_t n = names.size();
  H5::DataSpace space(1, &n);
  where.createAttribute(key, type, space).write(type, buffer.data());
}

inline void write_dataset(H5::Group& group, const std::string& path, const std::vector<hsize_t>& dims,
                   const std::vector<float>& data) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::LinkCreatPropList links;
  links.setCreateIntermediateGroup(true);  // "block1_conv1/kernel:0" lives in a subgroup
  group.createDataSet(path, H5::PredType::IEEE_F32LE, space, H5::DSetCreatPropList::DEFAULT,
                      H5::DSetAccPropList::DEFAULT, links)
      .write(data.data(), H5::PredType::NATIVE_FLOAT);
}

// A Caffe blob holding `t`: with the deprecated 4-D (num, channels, height, width), padded with leading 1s as
// VGG-16's file has them, or with a BlobShape.
inline void set_blob(caffe::BlobProto* blob, const Tensor& t, bool legacy_dims) {
  if (legacy_dims) {
    Shape s = t.shape();
    while (s.size() < 4) s.insert(s.begin(), 1);
    blob->set_num(s[0]);
    blob->set_channels(s[1]);
    blob->set_height(s[2]);
    blob->set_width(s[3]);
  } else {
    for (const int64_t d : t.shape()) blob->mutable_shape()->add_dim(d);
  }
  for (int64_t i = 0; i < t.numel(); ++i) blob->add_data(t.data()[i]);
}

}  // namespace affctx::testing
