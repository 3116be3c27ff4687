// affctx params --config C.yaml [--set k=v ...]: every lr_mult and decay_mult rule of the config with the
// parameters of its network that it decides, and what is frozen (the same check a training does at its start).
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "layers/affcontext.h"
#include "model/experiment.h"

namespace affctx::apps {
namespace {

struct ParamsArgs {
  std::string config;
  std::vector<std::string> set;
};

Registration params_command("params", "The config's lr_mult / decay_mult rules and the parameters each one decides",
                            [](CLI::App& sub) {
  auto args = std::make_shared<ParamsArgs>();
  sub.add_option("--config,-c", args->config, "experiment config")->required()->check(CLI::ExistingFile);
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.callback([args] {
    const train::Experiment ex = train::load_experiment(args->config, args->set);
    Rng init_rng(ex.seed);
    const AffContext model(ex.model, init_rng);
    std::cout << train::describe_parameter_rules(ex.solver, model.named_parameters());
  });
});

}  // namespace
}  // namespace affctx::apps
