// YAML files: a training config through the real reader with its whole validation (model/experiment.h), an arm
// model (robot/arm_model.h) and an `affctx act` config (robot/act.h). Errors name the file; most also the key.
#include "model/experiment.h"
#include "robot/act.h"
#include "robot/arm_model.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(yaml) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_config.yaml");
  const std::string name = file.filename().string();
  fuzz::expect_contract("load_experiment", name, [&] { train::load_experiment(file); });
  fuzz::expect_contract("load_arm_model", name, [&] { arm::load_arm_model(file); });
  fuzz::expect_contract("load_act_config", name, [&] { arm::load_act_config(file); });
}
