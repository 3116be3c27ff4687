// A pinhole camera's intrinsics at one image size, in pixels with pixel centres at integer coordinates (OpenCV's
// convention): pixel (u, v) with camera depth z is the camera point ((u - cx) z / fx, (v - cy) z / fy, z).
// The renderer, the preprocessing of real frames (the support plane) and the arm's camera share this one type.
#pragma once

namespace affctx {

struct CameraIntrinsics {
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;  // Kinect v1 at 640x480
  int width = 640, height = 480;

  // The same camera at another resolution: the focal lengths scale with the image and the image's centre stays its
  // centre (cx' = (cx + 0.5) * new_width / width - 0.5). Throws std::invalid_argument on a size below 1x1.
  CameraIntrinsics resized(int new_width, int new_height) const;

  // Whether `other` back-projects a pixel to the same ray (the same fx, fy, cx, cy exactly; the size aside).
  bool same_projection(const CameraIntrinsics& other) const {
    return fx == other.fx && fy == other.fy && cx == other.cx && cy == other.cy;
  }
};

}  // namespace affctx
