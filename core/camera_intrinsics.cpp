#include "core/camera_intrinsics.h"

#include <stdexcept>
#include <string>

namespace affctx {

CameraIntrinsics CameraIntrinsics::resized(int new_width, int new_height) const {
  if (width < 1 || height < 1 || new_width < 1 || new_height < 1)
    throw std::invalid_argument("CameraIntrinsics::resized: image sizes must be at least 1x1 (from " +
                                std::to_string(width) + "x" + std::to_string(height) + " to " +
                                std::to_string(new_width) + "x" + std::to_string(new_height) + ")");
  CameraIntrinsics k = *this;
  const double sx = static_cast<double>(new_width) / width, sy = static_cast<double>(new_height) / height;
  k.fx = fx * sx;
  k.fy = fy * sy;
  k.cx = (cx + 0.5) * sx - 0.5;
  k.cy = (cy + 0.5) * sy - 0.5;
  k.width = new_width;
  k.height = new_height;
  return k;
}

}  // namespace affctx
