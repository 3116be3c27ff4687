// YAML files: a training config through the real reader with its whole validation (model/experiment.h), an arm
// model (robot/arm_model.h) and an `affctx act` config (robot/act.h). Errors name the file; most also the key.
#include "model/experiment.h"
#include "robot/act.h"
#include "robot/arm_model.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(yaml) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_config.yaml");
  fuzz::expect_contract_on_file("load_experiment", file, [&] { train::load_experiment(file); });
  fuzz::expect_contract_on_file("load_arm_model", file, [&] { arm::load_arm_model(file); });
  fuzz::expect_contract_on_file("load_act_config", file, [&] { arm::load_act_config(file); });
}
