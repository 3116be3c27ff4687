#include "model/experiment.h"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>

namespace affctx::train {
namespace {

using datasets::kUmdHeight;
using datasets::kUmdWidth;

constexpr double kHuge = std::numeric_limits<double>::max();

DeconvSpec read_deconv(Config& c, const std::string& key, const DeconvSpec& fallback) {
  const std::vector<int> v = c.get<std::vector<int>>(key, {fallback.kernel, fallback.stride, fallback.pad});
  if (v.size() != 3 || v[0] < 1 || v[1] < 1 || v[2] < 0)
    throw ConfigError(c.origin(key) + ": " + key + ": expected [kernel, stride, pad] with kernel, stride >= 1");
  return {v[0], v[1], v[2]};
}

// Reads the model's settings (AffContextConfig::visit_settings: keys, ranges, choices) under "model.".
struct ModelReader {
  Config& c;
  std::string p = "model.";
  template <class T>
  void number(const char* key, T& value, T lo, T hi) { value = c.get<T>(p + key, value, lo, hi); }
  void number(const char* key, int& value, int lo, int hi) { value = c.get<int>(p + key, value, lo, hi); }
  void choice(const char* key, std::string& value, const std::vector<std::string>& choices) {
    value = c.get<std::string>(p + key, value, choices);
  }
  void flag(const char* key, bool& value) { value = c.get<bool>(p + key, value); }
  void list(const char* key, std::vector<double>& value) { value = c.get<std::vector<double>>(p + key, value); }
  void deconv(const char* key, DeconvSpec& value) { value = read_deconv(c, p + key, value); }
};

AffContextConfig read_model(Config& c) {
  AffContextConfig m;
  ModelReader reader{c};
  AffContextConfig::visit_settings(m, reader);
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    // validate() names the field first ("model.deconv1: ..."): point at the line that set it.
    const std::string what = e.what();
    const std::string key = what.substr(0, what.find(':'));
    const std::string where = c.origin(key);
    throw ConfigError((where.empty() ? std::string("model") : where) + ": " + what);
  }
  return m;
}

datasets::DatasetOptions read_data(Config& c, const std::filesystem::path& config_path) {
  datasets::DatasetOptions d;
  c.get<std::string>("data.kind", "umd", {"umd"});
  d.root = c.get<std::string>("data.root");
  d.split.name = c.get<std::string>("data.split", "category", {"category", "instance", "novel", "image"});
  d.split.image_test_fraction = c.get<double>("data.image_test_fraction", 0.3, 0.0, 1.0);
  d.split.image_seed = static_cast<uint64_t>(c.get<int64_t>("data.split_seed", 0, 0, std::numeric_limits<int64_t>::max()));
  d.preprocess.depth_mode =
      datasets::parse_depth_mode(c.get<std::string>("data.depth_mode", "minmax", {"minmax", "fixed", "table"}));
  const std::vector<double> range = c.get<std::vector<double>>("data.depth_range_mm", {400.0, 1400.0});
  if (range.size() != 2 || !(range[0] < range[1]))
    throw ConfigError(c.origin("data.depth_range_mm") + ": data.depth_range_mm: expected [near, far] with near < far");
  d.preprocess.fixed_min_mm = static_cast<float>(range[0]);
  d.preprocess.fixed_max_mm = static_cast<float>(range[1]);
  d.preprocess.table_max_height_mm = static_cast<float>(c.get<double>("data.table_max_height_mm", 160.0, 1.0, 5000.0));
  // Every file of every frame must have this size (the real UMD frames are 640x480; `affctx synth` can write
  // smaller ones), so a stray file of another size is an error naming it rather than a silent resize.
  const std::vector<int> frame_size = c.get<std::vector<int>>("data.frame_size", {kUmdWidth, kUmdHeight});
  if (frame_size.size() != 2 || frame_size[0] < 1 || frame_size[1] < 1)
    throw ConfigError(c.origin("data.frame_size") + ": data.frame_size: expected [width, height] with both >= 1");
  d.expected_width = frame_size[0];
  d.expected_height = frame_size[1];
  // The depth camera's pinhole intrinsics in pixels of frames of data.frame_size (table mode back-projects depth
  // with them). Default: the Kinect's at 640x480 scaled to the frame size, as a smaller synthetic frame is the
  // 640x480 view resized (pixel centres: cx = (319.5 + 0.5) * scale - 0.5).
  const CameraIntrinsics kinect = CameraIntrinsics{}.resized(d.expected_width, d.expected_height);
  const std::vector<double> k =
      c.get<std::vector<double>>("data.intrinsics", {kinect.fx, kinect.fy, kinect.cx, kinect.cy});
  if (k.size() != 4 || !(k[0] > 0) || !(k[1] > 0) || !(k[2] >= 0 && k[2] <= d.expected_width) ||
      !(k[3] >= 0 && k[3] <= d.expected_height))
    throw ConfigError(c.origin("data.intrinsics") + ": data.intrinsics: expected [fx, fy, cx, cy] in pixels with " +
                      "fx, fy > 0, 0 <= cx <= " + std::to_string(d.expected_width) + " and 0 <= cy <= " +
                      std::to_string(d.expected_height) + " (data.frame_size)");
  d.preprocess.intrinsics = {k[0], k[1], k[2], k[3], d.expected_width, d.expected_height};
  d.preprocess.shorter_side = c.get<int>("data.shorter_side", 600, 16, 4096);
  d.preprocess.max_side = c.get<int>("data.max_side", 1000, 16, 8192);
  d.flip = c.get<bool>("data.flip", true);
  d.object_zoom = static_cast<float>(c.get<double>("data.object_zoom", 0.0, 0.0, 8.0));
  d.skip_bad = c.get<bool>("data.skip_bad", false);
  d.cache_dir = c.get<std::string>("data.cache_dir", "");
  d.cache_deflate = c.get<int>("data.cache_deflate", d.cache_deflate, 0, 9);
  (void)config_path;
  return d;
}

}  // namespace

Experiment read_experiment(Config& c, const std::filesystem::path& config_path) {
  Experiment e;
  e.config_path = config_path;
  e.name = config_path.stem().string();
  e.data = read_data(c, config_path);
  e.prefetch = c.get<int>("data.prefetch", 4, 1, 256);
  const std::vector<double> jitter = c.get<std::vector<double>>("data.scale_jitter", {1.0, 1.0});
  if (jitter.size() != 2 || !(jitter[0] >= 0.25 && jitter[0] <= jitter[1] && jitter[1] <= 4.0))
    throw ConfigError(c.origin("data.scale_jitter") +
                      ": data.scale_jitter: expected [lo, hi] with 0.25 <= lo <= hi <= 4 (zoom factors)");
  e.scale_jitter_min = static_cast<float>(jitter[0]);
  e.scale_jitter_max = static_cast<float>(jitter[1]);
  e.model = read_model(c);
  e.pretrained = c.get<std::string>("model.pretrained", "");
  if (!e.pretrained.empty() && e.model.input_std != 1.0)
    throw ConfigError(c.origin("model.input_std") + ": model.input_std: must be 1 with model.pretrained (" +
                      c.origin("model.pretrained") + "): ImageNet VGG-16 weights expect the mean-subtracted input in "
                      "raw 0..255 units; the from-scratch scaling (60) is for He-initialised networks only");

  SolverSpec& s = e.solver;
  s.lr = c.get<double>("solver.lr", s.lr, 0.0, 10.0);
  if (!(s.lr > 0.0))  // the range is inclusive; a zero base rate would only fail later, in the schedule
    throw ConfigError(c.origin("solver.lr") + ": solver.lr: must be > 0, got 0");
  s.momentum = c.get<double>("solver.momentum", s.momentum, 0.0, 0.999);
  s.ema_decay = c.get<double>("solver.ema_decay", s.ema_decay, 0.0, 0.99999);
  s.weight_decay = c.get<double>("solver.weight_decay", s.weight_decay, 0.0, 1.0);
  s.epochs = c.get<int>("solver.epochs", s.epochs, 1, 100000);
  s.iterations = c.get<int64_t>("solver.iterations", s.iterations, 0, std::numeric_limits<int64_t>::max());
  s.lr_step_epochs = c.get<double>("solver.lr_step_epochs", s.lr_step_epochs, 0.0, 100000.0);
  s.lr_gamma = c.get<double>("solver.lr_gamma", s.lr_gamma, 1e-6, 1.0);
  s.warmup_iterations = c.get<int64_t>("solver.warmup_iterations", s.warmup_iterations, 0, 100000000);
  s.clip_grad_norm = c.get<double>("solver.clip_grad_norm", s.clip_grad_norm, 0.0, kHuge);
  s.bias_lr_mult = c.get<double>("solver.bias_lr_mult", s.bias_lr_mult, 0.0, 100.0);
  s.ims_per_batch = c.get<int>("solver.ims_per_batch", s.ims_per_batch, 1, 1024);
  s.base_batch = c.get<int>("solver.base_batch", s.base_batch, 1, 1 << 20);
  s.lr_scaling = c.get<std::string>("solver.lr_scaling", s.lr_scaling, {"linear", "sqrt", "none"});
  for (const char* map : {"solver.lr_mult", "solver.decay_mult"}) {
    std::vector<NameRule>& rules = std::string(map) == "solver.lr_mult" ? s.lr_mult : s.decay_mult;
    for (const std::string& pattern : c.subkeys(map)) {
      const std::string key = std::string(map) + "." + pattern;
      rules.push_back({pattern, c.get<double>(key, 1.0, 0.0, 100.0), c.origin(key)});
    }
  }

  e.seed = static_cast<uint64_t>(c.get<int64_t>("seed", 1, 0, std::numeric_limits<int64_t>::max()));
  const std::string out = c.get<std::string>("output_dir", "");
  e.output_dir = out.empty() ? std::filesystem::path("runs") / e.name : std::filesystem::path(out);
  e.checkpoint_interval = c.get<int>("checkpoint.interval", 1000, 1, 100000000);
  e.keep_last = c.get<int>("checkpoint.keep_last", 3, 1, 1000);
  e.log_interval = c.get<int>("log.interval", 20, 1, 100000000);
  e.eval.side = c.get<std::string>("eval.side", "test", {"test", "train"});
  e.eval.limit = c.get<int>("eval.limit", 0, 0, 100000000);
  e.eval.overlays = c.get<int>("eval.overlays", 8, 0, 100000);
  e.eval.gallery = c.get<bool>("eval.gallery", true);
  e.eval.zoom = static_cast<float>(c.get<double>("eval.zoom", 0.0, 0.0, 8.0));
  c.check_unused();
  e.resolved_yaml = c.resolved_yaml();
  return e;
}

Experiment load_experiment(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  Config config = Config::load(path, overrides);
  return read_experiment(config, path);
}

namespace {

bool is_bias(const std::string& name) {
  const std::string suffix = ".bias";
  return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::vector<ParamGroupRule> parameter_rules(const SolverSpec& solver, const std::vector<NamedParameter>& params) {
  const std::vector<std::string> names = parameter_names(params);
  const std::vector<int> lr_rule = decide_rules(solver.lr_mult, names, "solver.lr_mult");
  const std::vector<int> decay_rule = decide_rules(solver.decay_mult, names, "solver.decay_mult");
  std::vector<ParamGroupRule> out;
  out.reserve(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const bool bias = is_bias(names[i]);
    double lr = lr_rule[i] >= 0 ? solver.lr_mult[lr_rule[i]].value : 1.0;
    if (bias) lr *= solver.bias_lr_mult;
    const double decay = decay_rule[i] >= 0 ? solver.decay_mult[decay_rule[i]].value : (bias ? 0.0 : 1.0);
    out.push_back({names[i], static_cast<float>(lr), static_cast<float>(decay)});
  }
  return out;
}

std::vector<std::string> frozen_parameters(const SolverSpec& solver, const std::vector<NamedParameter>& params) {
  std::vector<std::string> frozen;
  for (const ParamGroupRule& rule : parameter_rules(solver, params))
    if (rule.lr_mult == 0.0f) frozen.push_back(rule.prefix);
  return frozen;
}

std::string describe_parameter_rules(const SolverSpec& solver, const std::vector<NamedParameter>& params) {
  (void)parameter_rules(solver, params);  // the same errors as training would give
  const std::vector<std::string> names = parameter_names(params);
  std::ostringstream out;
  for (const char* map : {"solver.lr_mult", "solver.decay_mult"}) {
    const std::vector<NameRule>& rules = std::string(map) == "solver.lr_mult" ? solver.lr_mult : solver.decay_mult;
    const auto decided = names_decided_by_each_rule(rules, names, map);
    for (size_t r = 0; r < rules.size(); ++r) {
      out << map << "." << rules[r].pattern << " = " << rules[r].value;
      if (!rules[r].origin.empty()) out << "  (" << rules[r].origin << ")";
      out << ": " << decided[r].size() << " parameters\n";
      for (const std::string& name : decided[r]) out << "  " << name << "\n";
    }
  }
  int64_t frozen_elements = 0;
  size_t frozen_count = 0;
  const std::vector<ParamGroupRule> groups = parameter_rules(solver, params);
  for (size_t i = 0; i < groups.size(); ++i) {
    if (groups[i].lr_mult != 0.0f) continue;
    ++frozen_count;
    frozen_elements += params[i].second.value().numel();
  }
  out << "frozen: " << frozen_count << " of " << params.size() << " parameters (" << frozen_elements
      << " elements)\n";
  return out.str();
}

std::string config_fingerprint(const Experiment& experiment) {
  YAML::Node root = YAML::Load(experiment.resolved_yaml);
  if (root.IsMap()) {
    root.remove("seed");
    root.remove("output_dir");
  }
  YAML::Emitter canonical;
  canonical << root;
  // FNV-1a: stable across compilers and runs, unlike std::hash; collisions do not matter at this scale.
  uint64_t hash = 14695981039346656037ULL;
  for (const char c : std::string(canonical.c_str())) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

}  // namespace affctx::train
