// RoIAlign (He et al., Mask R-CNN): average of bilinear samples over each output bin of each region, so box
// coordinates are never rounded. Follows Detectron2's ROIAlign: a box (x1, y1, x2, y2) in input-image pixels is
// mapped to feature coordinates by spatial_scale and treated as continuous (no "+1" width, unlike layers/boxes.h);
// aligned = true shifts it by -0.5 feature pixel so that pixel centres line up (Detectron2's aligned=True); with
// aligned = false a region is at least 1 x 1 feature pixel (Detectron / Caffe2 RoIAlign). Samples more than one
// pixel outside the map read 0; samples just outside clamp to the border.
#pragma once

#include <array>
#include <vector>

#include "autograd/variable.h"
#include "layers/boxes.h"

namespace affctx {

struct RoIAlignOptions {
  int pooled_height = 7;
  int pooled_width = 7;
  float spatial_scale = 1.0f / 16.0f;  // feature pixels per image pixel
  int sampling_ratio = 0;  // samples per bin along each axis; 0: adaptive, ceil(region size / pooled size)
  bool aligned = false;
};

// features: [1, C, H, W] (one image; every RoI belongs to it); rois: [R] boxes in image pixels (constants, not
// differentiated) -> [R, C, pooled_height, pooled_width]. Differentiable in `features`.
template <typename T>
VariableT<T> roi_align(const VariableT<T>& features, const std::vector<Box>& rois, const RoIAlignOptions& options);
// rois: [R, 4] tensor of (x1, y1, x2, y2).
template <typename T>
VariableT<T> roi_align(const VariableT<T>& features, const TensorT<T>& rois, const RoIAlignOptions& options);

// Kernels on plain buffers (no graph). features: [C, H, W]; rois: R x 4 values; out: [R, C, PH, PW], overwritten.
template <typename T>
void roi_align_forward_kernel(const T* features, int channels, int height, int width, const T* rois, int num_rois,
                              const RoIAlignOptions& options, T* out);
// grad_out: [R, C, PH, PW] -> grad_features: [C, H, W], zeroed first, then the bilinear weights scatter-added.
// Threads split the channels, so overlapping RoIs never race.
template <typename T>
void roi_align_backward_kernel(const T* grad_out, int channels, int height, int width, const T* rois, int num_rois,
                               const RoIAlignOptions& options, T* grad_features);

}  // namespace affctx
