// An experiment: everything one YAML config file (with its bases and --set overrides) says about a run, read into
// the typed options of each library. Reading is the only place that knows the config schema; every key it does
// not read is reported by Config::check_unused() with its file and line.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "datasets/umd_dataset.h"
#include "layers/affcontext_config.h"
#include "core/config.h"
#include "model/name_rules.h"

namespace affctx::train {

struct SolverSpec {
  double lr = 0.001;
  double momentum = 0.9;
  double weight_decay = 0.0005;
  int epochs = 5;
  int64_t iterations = 0;  // > 0 overrides epochs
  double lr_step_epochs = 2;
  double lr_gamma = 0.1;
  int64_t warmup_iterations = 0;
  double clip_grad_norm = 0;
  double bias_lr_mult = 2;
  // Name rules (model/name_rules.h: dotted-name prefixes with * and ?): lr_mult 0 freezes. decay_mult sets the
  // weight-decay multiplier of what it matches, over the default (1 for weights, 0 for biases).
  std::vector<NameRule> lr_mult;
  std::vector<NameRule> decay_mult;
  // > 0: keep an exponential moving average of the weights (train/weight_average.h); weights.h5 then holds the
  // average and weights_last.h5 the last iterate. 0 (the default, and the paper): weights.h5 is the last iterate.
  double ema_decay = 0;
  // Data parallelism (train/trainer.h): each iteration takes ims_per_batch images on every rank (gradients
  // accumulated over them), an effective batch of ranks x ims_per_batch. solver.lr is the rate for base_batch images
  // (1, the paper's batch); lr_scaling "linear" multiplies it by effective batch / base_batch (Goyal et al. 2017),
  // "sqrt" by its square root (Krizhevsky 2014), "none" keeps it. solver.iterations and warmup_iterations count iterations of base_batch images, so a config
  // means the same training (images seen, rate per image) on any number of ranks.
  int ims_per_batch = 1;
  int base_batch = 1;
  std::string lr_scaling = "linear";
};

struct EvalSpec {
  std::string side = "test";
  int limit = 0;
  int overlays = 8;
  bool gallery = true;  // the best, median and worst frame per affordance (eval/gallery.h)
  float zoom = 0;  // > 1: a second pass on the window zoomed this much onto the top detection (model/zoom_pass.h)
};

struct Experiment {
  std::string name;              // the config file's stem ("affcontext_cpu")
  std::filesystem::path config_path;
  datasets::DatasetOptions data; // side is set by the user of the options (train for training)
  int prefetch = 4;
  // data.scale_jitter [lo, hi]: each training sample is zoomed about its box by a factor drawn log-uniformly from
  // [lo, hi] (datasets::zoom_sample). [1, 1] (the default, and the paper) leaves samples as they are.
  float scale_jitter_min = 1.f, scale_jitter_max = 1.f;
  AffContextConfig model;
  // model.pretrained: ImageNet VGG-16 weights (model/pretrained.h) copied into the network when a training starts
  // (not at a resume: the checkpoint holds what they became). Empty: the network keeps its initialisation.
  std::filesystem::path pretrained;
  SolverSpec solver;
  uint64_t seed = 1;
  std::filesystem::path output_dir;
  int checkpoint_interval = 1000;
  int keep_last = 3;
  int log_interval = 20;
  EvalSpec eval;
  std::string resolved_yaml;     // the fully resolved config, written beside the run's outputs
};

// Reads every key of the schema from `config` (defaults for the absent ones), then check_unused(). Throws
// ConfigError naming the key, file and line of the first bad value, or listing every unknown key.
Experiment read_experiment(Config& config, const std::filesystem::path& config_path);

// Loads `path` with `overrides` ("solver.lr=0.0005") and reads it.
Experiment load_experiment(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

// A 16-hex-digit digest of the resolved config with `seed` and `output_dir` left out: runs that differ only in
// their seed (and folder) share it, any other difference changes it. Seed sweeps are grouped by it.
std::string config_fingerprint(const Experiment& experiment);

// The SGD parameter groups of the solver for these parameters, one exact-name rule per parameter: the lr_mult
// rule that decides it (1 where none does), times bias_lr_mult for a bias (the Caffe convention of the public code),
// and its decay multiplier (1, 0 for a bias, unless a decay_mult rule says otherwise). Throws ConfigError naming the
// rule, file and line when an lr_mult or decay_mult rule matches no parameter, or two rules tie for one.
std::vector<ParamGroupRule> parameter_rules(const SolverSpec& solver, const std::vector<NamedParameter>& params);

// The freeze table: each lr_mult and decay_mult rule with its value, origin and the parameters it decides, one
// rule per line group; then the number of frozen parameters (and their element count).
std::string describe_parameter_rules(const SolverSpec& solver, const std::vector<NamedParameter>& params);

// The names of the parameters parameter_rules() freezes (lr_mult 0), in model order.
std::vector<std::string> frozen_parameters(const SolverSpec& solver, const std::vector<NamedParameter>& params);

}  // namespace affctx::train
