// im2col / col2im over a range of output positions, so a convolution can unfold its image one tile at a time
// into a bounded scratch buffer instead of materialising the whole [C*KH*KW, OH*OW] matrix.
#pragma once

#include <cstdint>

namespace affctx::kernels {

// A kernel of kernel_h x kernel_w taps sliding over an image of [channels, height, width] (zero padded), giving
// out_h x out_w output positions. Row r = (c*kernel_h + ky)*kernel_w + kx of the unfolded matrix holds tap
// (c, ky, kx) of every position; position p = oy*out_w + ox.
struct Im2colGeometry {
  int64_t channels = 0, height = 0, width = 0;
  int64_t kernel_h = 1, kernel_w = 1;
  int stride_y = 1, stride_x = 1;
  int pad_y = 0, pad_x = 0;
  int dilation_y = 1, dilation_x = 1;
  int64_t out_h = 0, out_w = 0;

  int64_t rows() const { return channels * kernel_h * kernel_w; }
  int64_t positions() const { return out_h * out_w; }
};

// image: [channels, height, width] -> cols: [rows(), p_end - p_begin], the taps of positions [p_begin, p_end);
// taps that fall in the padding are 0. cols is overwritten.
template <typename T>
void im2col(const Im2colGeometry& g, const T* image, int64_t p_begin, int64_t p_end, T* cols);

// The adjoint of im2col: image += fold(cols), adding every tap back onto the pixel it was read from (taps in the
// padding are dropped). Overlapping taps add up, so concurrent calls must not share an image channel.
template <typename T>
void col2im_add(const Im2colGeometry& g, const T* cols, int64_t p_begin, int64_t p_end, T* image);

}  // namespace affctx::kernels
