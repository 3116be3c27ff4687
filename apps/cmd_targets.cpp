// affctx targets --run R [--side test|train] [--limit N] [--arm F.yaml] [--out F.json]
// How far the grasp and place targets computed from a run's predictions lie from the truth, over a rendered
// dataset's frames (trials/target_check.h): a markdown table on stdout, the numbers in JSON with --out.
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "trials/target_check.h"
#include "core/atomic_file.h"

namespace affctx::apps {
namespace {

struct TargetsArgs {
  std::string run, side = "test", arm_config, out;
  int limit = 0;
  std::vector<std::string> set;
};

void run_targets(const TargetsArgs& args) {
  train::PredictorOptions options;
  options.overrides = args.set;
  const train::Predictor predictor = train::Predictor::from_run(args.run, options);
  const arm::ActConfig config = args.arm_config.empty() ? arm::ActConfig{} : arm::load_act_config(args.arm_config);
  arm::TargetCheckOptions check;
  check.side = args.side;
  check.limit = args.limit;
  check.log = &std::cout;
  std::cout << "affctx targets: " << predictor.weights().string() << " on the " << args.side << " side of "
            << predictor.experiment().data.root << "\n";
  const arm::TargetCheckReport report = arm::check_targets(predictor, config, check);
  std::cout << "\n" << report.table();
  if (!args.out.empty()) {
    write_file_atomically(args.out, report.to_json().dump(1) + "\n");
    std::cout << "written: " << args.out << "\n";
  }
}

Registration targets_command("targets", "Grasp and place targets from a run's predictions against a rendered dataset's truth",
                             [](CLI::App& sub) {
  auto args = std::make_shared<TargetsArgs>();
  sub.add_option("--run", args->run, "training run folder")->required();
  sub.add_option("--side", args->side, "test or train side of the split")->check(CLI::IsMember({"test", "train"}));
  sub.add_option("--limit", args->limit, "first N frames only (0: all)");
  sub.add_option("--arm", args->arm_config, "arm, camera and act config (default: built in)");
  sub.add_option("--out", args->out, "write the numbers as JSON");
  sub.add_option("--set", args->set, "override a key of the run's config (repeatable), e.g. data.root=DIR");
  sub.callback([args] { run_targets(*args); });
});

}  // namespace
}  // namespace affctx::apps
