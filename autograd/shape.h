// Shapes and shape errors.
// A Shape is a list of dimension sizes, outermost first (row-major). Every op checks the shapes it is given and
// throws ShapeError naming the op and the offending shapes, so a user sees "conv2d: input [1,3,32,32] and weight
// [16,4,3,3]: channel mismatch" instead of a crash.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

namespace affctx {

using Shape = std::vector<int64_t>;

// "[2,3,4]"
std::string shape_str(const Shape& shape);

// Product of the dimensions (1 for a scalar shape {}).
int64_t shape_numel(const Shape& shape);

// Normalises a possibly negative axis against `rank`; throws ShapeError naming `op` when out of range.
int normalize_axis(int axis, int rank, const char* op);

// A tensor of `shape` viewed around `axis` as [outer, size, inner] (row-major): element (o, k, i) sits at
// (o * size + k) * inner + i. Softmax, the losses and the shape ops all walk tensors this way.
struct AxisView {
  int64_t outer = 1, size = 1, inner = 1;
  int64_t lanes() const { return outer * inner; }
};
AxisView axis_view(const Shape& shape, int axis);

class ShapeError : public std::invalid_argument {
 public:
  explicit ShapeError(const std::string& what) : std::invalid_argument(what) {}
};

// Throws ShapeError("<op>: <message>") when `ok` is false.
inline void check_shape(bool ok, const char* op, const std::string& message) {
  if (!ok) throw ShapeError(std::string(op) + ": " + message);
}

}  // namespace affctx
