// Colour and depth images (JPEG, 8- and 16-bit PNG and whatever else OpenCV decodes) through read_rgbd, the reader
// of `affctx infer` and `affctx act`: the same bytes as the colour file and as the depth file.
#include "datasets/frame_io.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(image) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_frame.png");
  fuzz::expect_contract_on_file("read_rgbd", file, [&] { datasets::read_rgbd(file.string(), file.string()); });
}
