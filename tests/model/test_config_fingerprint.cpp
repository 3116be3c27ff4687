// config_fingerprint (experiment.h): the key by which `affctx tables --aggregate-seeds` groups the seeds of a sweep.
#include <gtest/gtest.h>

#include "model/experiment.h"

namespace affctx::train {
namespace {

std::string fingerprint_of(const std::string& config, std::vector<std::string> overrides) {
  return config_fingerprint(load_experiment(std::string(AFFCTX_SOURCE_DIR) + "/configs/" + config, overrides));
}

TEST(ConfigFingerprint, IgnoresSeedAndOutputFolderOnly) {
  const std::string seed1 = fingerprint_of("obj_wise_cpu.yaml", {"seed=1", "output_dir=runs/a/seed1"});
  EXPECT_EQ(seed1.size(), 16u);
  EXPECT_EQ(seed1.find_first_not_of("0123456789abcdef"), std::string::npos) << seed1;
  EXPECT_EQ(seed1, fingerprint_of("obj_wise_cpu.yaml", {"seed=2", "output_dir=runs/a/seed2"}));
  EXPECT_EQ(seed1, fingerprint_of("obj_wise_cpu.yaml", {}));

  EXPECT_NE(seed1, fingerprint_of("obj_wise_attention_cpu.yaml", {"seed=1"})) << "another variant";
  EXPECT_NE(seed1, fingerprint_of("obj_wise.yaml", {"seed=1"})) << "the paper-scale twin";
  EXPECT_NE(seed1, fingerprint_of("obj_wise_cpu.yaml", {"solver.iterations=3"}));
  EXPECT_NE(seed1, fingerprint_of("obj_wise_cpu.yaml", {"data.root=/elsewhere"}));
}

}  // namespace
}  // namespace affctx::train
