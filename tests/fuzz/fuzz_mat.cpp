// MATLAB label and rank files (label.mat, label_rank.mat; v5 and the HDF5-based v7.3), through both readers of each:
// datasets/mat_io.h's at the UMD size and at any size, and datasets/frame_io.h's, which a loader calls.
#include "datasets/frame_io.h"
#include "datasets/mat_io.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(mat) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_label.mat");
  fuzz::expect_contract_on_file("read_label_mat", file, [&] { datasets::read_label_mat(file.string()); });
  fuzz::expect_contract_on_file("read_label_mat (any size)", file,
                                [&] { datasets::read_label_mat(file.string(), 0, 0); });
  fuzz::expect_contract_on_file("read_rank_mat (any size)", file,
                                [&] { datasets::read_rank_mat(file.string(), 0, 0); });
  fuzz::expect_contract_on_file("read_label_file", file, [&] { datasets::read_label_file(file.string()); });
  fuzz::expect_contract_on_file("read_rank_file", file, [&] { datasets::read_rank_file(file.string()); });
}
