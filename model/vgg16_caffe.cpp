// VGG-16 from a .caffemodel (model/vgg16_file.h). The blobs are used as stored: Caffe's layout and convention are
// the ones model/vgg16_file.h states.
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <stdexcept>

#include "model/proto/caffe_weights.pb.h"
#include "model/vgg16_file.h"

namespace affctx::train {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

// A blob's shape: BlobShape when present, else the deprecated (num, channels, height, width) with the leading 1s
// that old files pad with dropped (fc6's weight is 1 x 1 x 4096 x 25088 in VGG-16's file).
Shape blob_shape(const caffe::BlobProto& blob, int wanted_rank) {
  Shape shape;
  if (blob.has_shape()) {
    for (const int64_t d : blob.shape().dim()) shape.push_back(d);
  } else {
    shape = {blob.num(), blob.channels(), blob.height(), blob.width()};
    while (static_cast<int>(shape.size()) > wanted_rank && shape.front() == 1) shape.erase(shape.begin());
  }
  return shape;
}

Tensor blob_tensor(const std::filesystem::path& path, const std::string& name, const caffe::BlobProto& blob,
                   int wanted_rank) {
  const Shape shape = blob_shape(blob, wanted_rank);
  // The values are in the file, so a shape that holds more than the blob has is refused before anything is
  // allocated (a negative or overflowing dimension included).
  const int64_t available = std::max<int64_t>(blob.data_size(), blob.double_data_size());
  int64_t count = 1;
  for (const int64_t d : shape) {
    if (d < 0 || (d > 0 && count > available / d)) {
      fail(path, name + ": the blob's shape " + shape_str(shape) + " does not match its " + std::to_string(available) +
                     " values");
    }
    count *= d;
  }
  Tensor t(shape);
  if (blob.data_size() == count) {
    for (int64_t i = 0; i < count; ++i) t.data()[i] = blob.data(static_cast<int>(i));
  } else if (blob.double_data_size() == count) {
    for (int64_t i = 0; i < count; ++i) t.data()[i] = static_cast<float>(blob.double_data(static_cast<int>(i)));
  } else {
    fail(path, name + ": the blob's shape " + shape_str(shape) + " holds " + std::to_string(count) +
                   " values but it has " + std::to_string(blob.data_size()) + " (float) / " +
                   std::to_string(blob.double_data_size()) + " (double)");
  }
  return t;
}

template <typename Layer>
void take_layer(const std::filesystem::path& path, const Layer& layer, Vgg16File* out) {
  for (int b = 0; b < layer.blobs_size(); ++b)
    out->tensors.push_back(layer.name() + "/blobs[" + std::to_string(b) + "]");
  if (layer.blobs_size() == 0) return;  // ReLU, pooling, data, loss layers
  const std::string& name = layer.name();
  const bool conv = name.rfind("conv", 0) == 0;
  const bool fc = name == "fc6" || name == "fc7" || name == "fc8";
  if (!conv && !fc) return;  // another network's layer: reported as unused
  if (layer.blobs_size() != 2) fail(path, name + ": expected 2 blobs (weight, bias), found " + std::to_string(layer.blobs_size()));
  Vgg16Layer v;
  v.weight = blob_tensor(path, name + "/blobs[0]", layer.blobs(0), conv ? 4 : 2);
  v.bias = blob_tensor(path, name + "/blobs[1]", layer.blobs(1), 1);
  if (v.weight.dim() != (conv ? 4 : 2) || v.bias.dim() != 1 || v.bias.size(0) != v.weight.size(0))
    fail(path, name + ": weight " + shape_str(v.weight.shape()) + " and bias " + shape_str(v.bias.shape()) +
                   " are not a VGG-16 " + (conv ? "conv" : "fully connected layer"));
  v.file_names = {name + "/blobs[0]", name + "/blobs[1]"};
  out->layers[name] = std::move(v);
}

}  // namespace

Vgg16File read_caffe_vgg16(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail(path, "cannot open");
  caffe::NetParameter net;
  bool parsed = false;
  {
    google::protobuf::io::FileInputStream file(fd);
    google::protobuf::io::CodedInputStream coded(&file);
    coded.SetTotalBytesLimit(INT_MAX);  // VGG-16's file is 528 MB; older protobufs stop at 64 MB by default
    parsed = net.ParseFromCodedStream(&coded) && coded.ConsumedEntireMessage();
  }
  ::close(fd);
  if (!parsed) fail(path, "not a Caffe NetParameter (.caffemodel), or truncated");
  Vgg16File out;
  out.format = PretrainedFormat::kCaffe;
  out.path = path;
  for (const caffe::V1LayerParameter& layer : net.layers()) take_layer(path, layer, &out);
  for (const caffe::LayerParameter& layer : net.layer()) take_layer(path, layer, &out);
  if (out.tensors.empty()) fail(path, "a Caffe NetParameter without any parameter blob (a .prototxt, not weights?)");
  return out;
}

}  // namespace affctx::train
