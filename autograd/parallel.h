// When an elementwise loop is worth threading. Below this many elements the OpenMP fork/join costs more than the
// loop; above it (a VGG feature map is millions of elements) the loop is memory-bound and splits well.
#pragma once

#include <cstdint>

namespace affctx {

constexpr int64_t kParallelMinElements = 32768;

}  // namespace affctx
