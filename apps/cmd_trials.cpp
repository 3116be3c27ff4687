// affctx trials: the paper's manipulation trials on rendered table-tops with the simulated arm (trials/trials.h).
//   affctx trials --run [NAME=]R [--baseline-run [NAME=]R2 ...] [--ground-truth] [--detector-run D]
//                 --scenario seen|multiple|unseen|task|pddl|all [--trials 10] [--seed S] [--out DIR]
// Every method runs on the same scenes. Prints the tables (Perc / Plan / Act per object and method, the paper's
// published row first) and the failure kinds; writes DIR/tables.md, tables.tex, failures.md, trials.jsonl (one
// JSON record per trial) and, unless --no-pictures, DIR/pictures/<scenario>/<row>/<method>_<trial>.jpg.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "apps/data_dir.h"
#include "apps/report_page.h"
#include "trials/trial_report.h"
#include "trials/trials.h"
#include "core/atomic_file.h"
#include "datasets/frame_io.h"
#include "core/progress.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

struct TrialsArgs {
  std::string run, detector_run, scenario = "all", out = "trials", arm_config, data_dir;
  std::vector<std::string> baselines;
  bool ground_truth = false, no_pictures = false;
  int trials = 10;
  uint64_t seed = 1;
  double grasp_slip = 0, pose_jitter = 0, yaw_jitter = 0;
};

// "NAME=DIR", or "DIR" (no name: the caller names it after its variant).
std::pair<std::string, std::string> named_run(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq != std::string::npos && eq > 0) return {text.substr(0, eq), text.substr(eq + 1)};
  return {"", text};
}

std::string slug(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

arm::TrialOptions trial_options(const TrialsArgs& args) {
  arm::TrialOptions options;
  options.seed = args.seed;
  if (!args.arm_config.empty()) options.config = arm::load_act_config(args.arm_config);
  options.grasp_slip = args.grasp_slip;
  options.pose_jitter = args.pose_jitter;
  options.yaw_jitter_deg = args.yaw_jitter;
  options.pictures = !args.no_pictures;
  return options;
}

// The methods, and the models their functions call (kept alive here).
struct Methods {
  std::vector<std::unique_ptr<train::Predictor>> predictors;
  std::shared_ptr<train::Predictor> detector;  // --detector-run
  std::vector<arm::TrialMethod> methods;
};

// Each run's affordance detector (named after its variant unless NAME=DIR), with the classes of a class-aware
// detector for the compound tasks; the ground truth last. Prints each method.
Methods trial_methods(const TrialsArgs& args, bool compound) {
  Methods all;
  if (!args.detector_run.empty()) {
    all.detector =
        std::make_shared<train::Predictor>(arm::load_class_detector(args.detector_run, "trials: --detector-run"));
  }
  std::vector<arm::TrialMethod>& methods = all.methods;
  std::vector<std::string> runs;
  if (!args.run.empty()) runs.push_back(args.run);
  runs.insert(runs.end(), args.baselines.begin(), args.baselines.end());
  for (const auto& text : runs) {
    auto [name, dir] = named_run(text);
    all.predictors.push_back(std::make_unique<train::Predictor>(train::Predictor::from_run(dir)));
    const train::Predictor* p = all.predictors.back().get();
    if (name.empty()) {
      // The paper's name of the variant ("AffContext", "Obj-wise", "AffNet"), the folder added when two share it.
      name = p->model().config().variant_name();
      for (const auto& other : methods)
        if (other.name == name) name += " (" + fs::path(dir).lexically_normal().filename().string() + ")";
    }
    for (const auto& other : methods)
      if (other.name == name) throw std::invalid_argument("trials: two methods named '" + name + "' (use NAME=DIR)");
    arm::TrialMethod m;
    m.name = name;
    m.predict = [p](const cv::Mat& bgr, const cv::Mat& depth) { return p->predict(bgr, depth); };
    // A class-aware run names its own detections; others take the --detector-run's classes.
    const train::Predictor* classes = p->model().config().detector == "classes" ? p : all.detector.get();
    if (classes)
      m.classes = [classes](const cv::Mat& bgr, const cv::Mat& depth) {
        return arm::class_detections(classes->predict(bgr, depth));
      };
    std::cout << "method " << name << ": " << p->weights().string();
    if (compound)
      std::cout << (classes ? std::string(", classes from ") + (classes == p ? "itself" : args.detector_run)
                            : std::string(", no class-aware detector (--detector-run): the compound tasks fail Perception"));
    std::cout << "\n";
    methods.push_back(std::move(m));
  }
  if (args.ground_truth) methods.push_back({"ground truth", {}, {}});
  return all;
}

// Every case's trials, each method on the same scene, with the progress; writes the pictures, and trials.jsonl
// after each case (a stopped run keeps the cases it finished). done: the scenes run so far.
std::vector<arm::TrialResult> run_cases(const std::vector<arm::TrialCase>& cases,
                                        const std::vector<arm::TrialMethod>& methods, const arm::TrialOptions& options,
                                        const TrialsArgs& args, const fs::path& out, int64_t& done) {
  ProgressOptions po;
  po.total_iterations = static_cast<int64_t>(cases.size()) * args.trials;
  po.log_every = 10;
  Progress progress(std::cout, po);
  std::vector<arm::TrialResult> results;
  std::string jsonl;
  for (const arm::TrialCase& c : cases) {
    for (int k = 0; k < args.trials; ++k) {
      const auto ts = std::chrono::steady_clock::now();
      const sim::TabletopScene scene = arm::trial_scene(c, k, args.seed);
      const sim::TabletopFrame frame = sim::render_tabletop(scene);
      double acted = 0;
      for (const auto& m : methods) {
        arm::TrialResult r = arm::run_trial(c, k, scene, frame, m, options);
        acted += r.act;
        if (options.pictures && !r.picture.empty()) {
          const fs::path picture = out / "pictures" / c.scenario /
                                   (slug(c.row) + (c.similar.empty() ? "" : c.similar == "yes" ? "_similar" : "_dissimilar")) /
                                   (slug(m.name) + "_" + std::to_string(k + 1) + ".jpg");
          fs::create_directories(picture.parent_path());
          datasets::write_image_atomically(picture, r.picture);
          r.log["picture"] = fs::relative(picture, out).string();
          r.picture.release();
        }
        jsonl += r.log.dump() + "\n";
        results.push_back(std::move(r));
      }
      ++done;
      // The running share of trials done (all methods) over the last scenes.
      progress.update(done, {{"done", acted / static_cast<double>(methods.size())}}, std::nan(""),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
    }
    write_file_atomically(out / "trials.jsonl", jsonl);  // a stopped run keeps the cases it finished
  }
  progress.finish();
  return results;
}

void run_trials(const TrialsArgs& args) {
  if (args.trials < 1) throw std::invalid_argument("trials: --trials must be at least 1");
  if (args.run.empty() && !args.ground_truth)
    throw std::invalid_argument("trials: give --run R (a trained model) or --ground-truth (or both)");
  const std::vector<arm::TrialCase> cases = arm::trial_cases(args.scenario);
  const auto paper = arm::read_paper_manipulation(published_data_dir(args.data_dir) / "paper_manipulation.csv");
  const arm::TrialOptions options = trial_options(args);

  // The methods: each run's affordance detector; the class-aware detector for the compound tasks.
  const bool compound =
      std::any_of(cases.begin(), cases.end(), [](const arm::TrialCase& c) { return c.scenario == "pddl"; });
  const Methods methods = trial_methods(args, compound);
  std::vector<std::string> method_names;
  for (const auto& m : methods.methods) method_names.push_back(m.name);

  const fs::path out = args.out;
  fs::create_directories(out);
  const auto t0 = std::chrono::steady_clock::now();
  int64_t done = 0;
  const std::vector<arm::TrialResult> results = run_cases(cases, methods.methods, options, args, out, done);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string md = arm::trial_tables(results, method_names, paper, arm::TableFormat::kMarkdown);
  const std::string failures = arm::failure_table(results, method_names);
  write_file_atomically(out / "tables.md", md);
  write_file_atomically(out / "tables.tex", arm::trial_tables(results, method_names, paper, arm::TableFormat::kLatex));
  write_file_atomically(out / "failures.md", failures);
  std::cout << "\n" << md << "Failures:\n\n" << failures << "\n"
            << results.size() << " trials (" << done << " scenes x " << methods.methods.size() << " method(s)) in "
            << format_duration(seconds) << " -> " << out.string() << "/ (tables.md, tables.tex, failures.md, "
            << "trials.jsonl" << (options.pictures ? ", pictures/" : "") << ")\n";
  // The page is a view of the files just written: if it cannot be made, they still stand.
  try {
    write_report_page({{}, out, {}}, &std::cout);
  } catch (const std::exception& e) {
    std::cout << "warning: no report page: " << e.what() << "\n";
  }
}

Registration trials_command(
    "trials", "The paper's manipulation trials on rendered table-tops with the simulated arm: Perc / Plan / Act tables",
    [](CLI::App& sub) {
      auto args = std::make_shared<TrialsArgs>();
      sub.add_option("--run", args->run,
                     "the affordance detector: a training run folder (named after its variant), NAME=DIR to name it");
      sub.add_option("--baseline-run", args->baselines, "more runs to compare on the same scenes (repeatable, NAME=DIR)");
      sub.add_flag("--ground-truth", args->ground_truth, "also a perfect detector (the scene's truth): the chain alone");
      sub.add_option("--detector-run", args->detector_run,
                     "a class-aware run (model.detector: classes) naming the objects in the compound tasks");
      sub.add_option("--scenario", args->scenario, "seen | multiple | unseen | task | pddl | all")
          ->capture_default_str()
          ->check(CLI::IsMember({"seen", "multiple", "unseen", "task", "pddl", "all"}));
      sub.add_option("--trials", args->trials, "trials per object")->capture_default_str();
      sub.add_option("--seed", args->seed, "scene seed (same seed, same scenes)")->capture_default_str();
      sub.add_option("--out", args->out, "output folder")->capture_default_str();
      sub.add_option("--arm", args->arm_config, "arm, camera and act config (default: built in)");
      sub.add_option("--data-dir", args->data_dir, "folder holding paper_manipulation.csv (default: installed)");
      sub.add_flag("--no-pictures", args->no_pictures, "write no per-trial pictures");
      sub.add_option("--grasp-slip", args->grasp_slip, "noise: m, the object's slip in the hand at each grasp (sd)")
          ->capture_default_str();
      sub.add_option("--pose-jitter", args->pose_jitter, "noise: m, objects moving between perception and action (sd)")
          ->capture_default_str();
      sub.add_option("--yaw-jitter", args->yaw_jitter, "noise: degrees, objects turning between perception and action (sd)")
          ->capture_default_str();
      sub.callback([args] { run_trials(*args); });
    });

}  // namespace
}  // namespace affctx::apps
