// `affctx bench network`: times the whole AffContext network of a config on a synthetic scene (no dataset):

// one training iteration (forward_train + backward + SGD step) and one inference pass, as the median of N runs
// after a warm-up, with the forward time and FLOPs of each part (backbone, RPN, detection head, mask branch) and
// the time spent in the non-network target code, and the process's peak memory after each phase.
// scripts/compare_network_torch.sh runs it beside the PyTorch twin (scripts/torch_affcontext.py).
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.h"
#include "apps/process_cpu_time.h"
#include "autograd/flops.h"
#include "core/statistics.h"
#include "datasets/preprocess.h"
#include "layers/affcontext.h"
#include "model/experiment.h"
#include "train/memory.h"
#include "model/pretrained.h"
#include "train/sgd.h"

namespace affctx::apps {
namespace {

// The UMD frames are 640x480; the network sees them resized by the config's shorter_side / max_side.
constexpr int kFrameWidth = 640, kFrameHeight = 480;
constexpr const char* kParts[] = {"backbone", "rpn", "detection", "mask", "targets", "losses"};

struct Options {
  std::string config;
  std::vector<std::string> overrides;
  int iterations = 5;
  int warmup = 1;
  int threads = 2;
  bool json = false;
};

// CPU seconds of the whole process (all threads): on a shared machine it shows the work apart from the waiting.
// A synthetic preprocessed frame: noise of the input's magnitude with one brighter object, the object's box,
// and a label map splitting the object into two affordances (grasp on the left, wrap-grasp on the right), so
// every loss term and target of the training step has something to compute.
struct Scene {
  Tensor image;  // [1, 3, H, W]
  float scale = 1;
  GroundTruth gt;
};

Scene make_scene(int width, int height, float scale, Rng& rng) {
  Scene s;
  s.scale = scale;
  // A large object, so that the RoI sampling finds its full foreground share (9 of 36) among the proposals.
  const int x1 = width / 5, x2 = width * 4 / 5 - 1, y1 = height / 8, y2 = height * 7 / 8 - 1;
  s.gt.box = {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2), static_cast<float>(y2)};
  s.gt.label = cv::Mat::zeros(height, width, CV_8UC1);
  const int split = x1 + (x2 - x1) * 2 / 5;
  s.gt.label(cv::Rect(x1, y1, split - x1, y2 - y1 + 1)).setTo(1);
  s.gt.label(cv::Rect(split, y1, x2 - split + 1, y2 - y1 + 1)).setTo(5);
  s.gt.attributes.fill(0.0f);
  s.gt.attributes[0] = s.gt.attributes[4] = 1.0f;
  for (int a = 0; a < kNumAffordances; ++a) {
    cv::Mat rank;
    cv::compare(s.gt.label, a + 1, rank, cv::CMP_EQ);  // 255 where present
    s.gt.ranks.push_back(rank / 255);                    // rank 1 where present, 0 elsewhere
  }
  s.image = Tensor({1, 3, height, width});
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const bool object = s.gt.label.at<uint8_t>(y, x) != 0;
        s.image[(static_cast<int64_t>(c) * height + y) * width + x] =
            static_cast<float>(rng.uniform(-60, 60) + (object ? 80 : 0));
      }
  return s;
}

// The timed runs of one phase. Seconds are reported as medians; FLOPs and RoI counts are the last run's (the
// foreground count, and with it the mask FLOPs, can change from run to run as the sampled RoIs change).
struct PhaseStats {
  std::vector<double> seconds, cpu_seconds, backward, step;
  std::vector<ForwardProfile> profiles;
  int64_t peak_rss_bytes = 0;
};

nlohmann::json part_json(const std::vector<ForwardProfile>& profiles, PartCost ForwardProfile::*member) {
  std::vector<double> seconds;
  for (const ForwardProfile& p : profiles) seconds.push_back((p.*member).seconds);
  return {{"seconds", median(seconds)}, {"flops", profiles.empty() ? 0.0 : (profiles.back().*member).flops}};
}

nlohmann::json phase_json(const PhaseStats& s, bool training) {
  const double seconds = median(s.seconds);
  nlohmann::json parts;
  const std::pair<const char*, PartCost ForwardProfile::*> members[std::size(kParts)] = {
      {"backbone", &ForwardProfile::backbone}, {"rpn", &ForwardProfile::rpn},
      {"detection", &ForwardProfile::detection}, {"mask", &ForwardProfile::mask},
      {"targets", &ForwardProfile::targets},   {"losses", &ForwardProfile::losses}};
  double flops = 0;
  for (const auto& [name, member] : members) {
    parts[name] = part_json(s.profiles, member);
    flops += parts[name]["flops"].get<double>();
  }
  const double targets = parts["targets"]["seconds"].get<double>();
  nlohmann::json out = {{"seconds", seconds},
                        {"images_per_second", seconds > 0 ? 1.0 / seconds : 0.0},
                        {"cpu_seconds", median(s.cpu_seconds)},
                        {"network_seconds", seconds - targets},
                        {"forward_flops", flops},
                        {"peak_rss_bytes", s.peak_rss_bytes},
                        {"detection_rois", s.profiles.empty() ? 0 : s.profiles.back().detection_rois},
                        {"mask_rois", s.profiles.empty() ? 0 : s.profiles.back().mask_rois},
                        {"parts", parts}};
  if (training) {
    out["backward_seconds"] = median(s.backward);
    out["step_seconds"] = median(s.step);
  }
  return out;
}

void print_phase(const char* title, const nlohmann::json& p) {
  std::cout << title << ": " << std::fixed << std::setprecision(4) << p["seconds"].get<double>() << " s ("
            << std::setprecision(2) << p["images_per_second"].get<double>() << " images/s; network without targets "
            << std::setprecision(4) << p["network_seconds"].get<double>() << " s; cpu " << p["cpu_seconds"].get<double>()
            << " s), peak RSS " << std::setprecision(1) << p["peak_rss_bytes"].get<double>() / (1 << 20) << " MiB, "
            << p["detection_rois"].get<int>() << " detection RoIs, " << p["mask_rois"].get<int>() << " mask RoIs\n";
  if (p.contains("backward_seconds"))
    std::cout << "  backward " << std::setprecision(4) << p["backward_seconds"].get<double>() << " s, SGD step "
              << p["step_seconds"].get<double>() << " s\n";
  std::cout << "  " << std::left << std::setw(10) << "part" << std::right << std::setw(12) << "forward_s"
            << std::setw(12) << "GFLOP" << std::setw(10) << "GFLOP/s\n";
  for (const char* name : kParts) {
    const nlohmann::json& part = p["parts"][name];
    const double s = part["seconds"].get<double>(), gf = part["flops"].get<double>() * 1e-9;
    std::cout << "  " << std::left << std::setw(10) << name << std::right << std::setprecision(4) << std::setw(12) << s
              << std::setprecision(3) << std::setw(12) << gf << std::setprecision(1) << std::setw(10)
              << (s > 0 ? gf / s : 0.0) << "\n";
  }
}

void run(const Options& opt) {
  if (opt.iterations < 1 || opt.warmup < 0 || opt.threads < 1)
    throw std::runtime_error("bench network: --iterations and --threads must be >= 1, --warmup >= 0");
  omp_set_num_threads(opt.threads);
  Eigen::setNbThreads(opt.threads);
  const train::Experiment ex = train::load_experiment(opt.config, opt.overrides);

  const float scale = datasets::resize_scale(kFrameWidth, kFrameHeight, ex.data.preprocess);
  const cv::Size size = datasets::scaled_size(kFrameWidth, kFrameHeight, scale);
  Rng scene_rng(ex.seed + 7);
  const Scene scene = make_scene(size.width, size.height, scale, scene_rng);

  Rng init_rng(ex.seed);
  AffContext model(ex.model, init_rng);
  const std::vector<NamedParameter> params = model.named_parameters();
  // With model.pretrained the network starts as a training would: a network of raw-pixel ImageNet units would
  // overflow from a random start.
  if (!ex.pretrained.empty())
    std::cout << train::import_pretrained(ex.pretrained, ex.model, params).summary() << "\n";
  int64_t parameter_count = 0;
  for (const auto& [name, p] : params) parameter_count += p.value().numel();
  train::SgdOptions sgd_options;
  sgd_options.momentum = static_cast<float>(ex.solver.momentum);
  sgd_options.weight_decay = static_cast<float>(ex.solver.weight_decay);
  sgd_options.clip_grad_norm = static_cast<float>(ex.solver.clip_grad_norm);
  train::Sgd sgd(params, sgd_options, train::parameter_rules(ex.solver, params));
  sgd.disable_frozen_gradients();
  Rng train_rng(ex.seed + 1);
  // The memory before the first run: the executable, the weights and the optimizer (no momentum yet).
  const int64_t setup_rss_bytes = train::memory_usage().rss_bytes;

  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };

  // Inference first: the peak RSS after it is the inference peak; training's larger graph comes after.
  PhaseStats infer;
  model.train(false);
  for (int r = 0; r < opt.warmup + opt.iterations; ++r) {
    ForwardProfile profile;
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    model.infer(scene.image, scene.scale, kFrameHeight, kFrameWidth, &profile);
    const double seconds = since(t0);
    if (r < opt.warmup) continue;
    infer.seconds.push_back(seconds);
    infer.cpu_seconds.push_back(process_cpu_seconds() - c0);
    infer.profiles.push_back(profile);
  }
  infer.peak_rss_bytes = train::memory_usage().peak_rss_bytes;

  PhaseStats training;
  model.train(true);
  const float lr = static_cast<float>(ex.solver.lr);
  for (int r = 0; r < opt.warmup + opt.iterations; ++r) {
    ForwardProfile profile;
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    const LossTerms losses = model.forward_train(scene.image, scene.scale, scene.gt, train_rng, &profile);
    const auto t1 = Clock::now();
    losses.total.backward();
    const auto t2 = Clock::now();
    sgd.step(lr);
    sgd.zero_grad();
    const double seconds = since(t0);
    if (!std::isfinite(losses.total.item()))
      throw std::runtime_error("bench network: the loss is not finite at run " + std::to_string(r + 1));
    if (r < opt.warmup) continue;
    training.seconds.push_back(seconds);
    training.cpu_seconds.push_back(process_cpu_seconds() - c0);
    training.backward.push_back(std::chrono::duration<double>(t2 - t1).count());
    training.step.push_back(since(t2));
    training.profiles.push_back(profile);
  }
  training.peak_rss_bytes = train::memory_usage().peak_rss_bytes;

  const nlohmann::json result = {{"config", opt.config},
                                 {"variant", ex.model.variant_name()},
                                 {"input", {size.width, size.height}},
                                 {"threads", opt.threads},
                                 {"iterations", opt.iterations},
                                 {"warmup", opt.warmup},
                                 {"setup_rss_bytes", setup_rss_bytes},
                                 {"parameters", parameter_count},
                                 {"train", phase_json(training, true)},
                                 {"infer", phase_json(infer, false)}};
  if (opt.json) {
    std::cout << result.dump(2) << "\n";
    return;
  }
  std::cout << ex.model.variant_name() << " (" << opt.config << "), input " << size.width << "x" << size.height
            << ", " << opt.threads << " threads, median of " << opt.iterations << " after " << opt.warmup
            << " warm-up; " << parameter_count << " parameters, RSS before the first run " << std::fixed
            << std::setprecision(1) << setup_rss_bytes / double(1 << 20) << " MiB\n";
  print_phase("train iteration", result["train"]);
  print_phase("inference", result["infer"]);
}

static Registration bench_network_command("bench network", "Time a training iteration and an inference pass of a config's network",
                        [](CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--config", opt->config, "Experiment YAML (its model and solver sections are used)")
      ->required()
      ->check(CLI::ExistingFile);
  sub.add_option("--set", opt->overrides, "Override a config key, e.g. --set model.fc_dim=512");
  sub.add_option("--iterations", opt->iterations, "Timed runs of each phase (the median is reported)")
      ->capture_default_str();
  sub.add_option("--warmup", opt->warmup, "Untimed runs of each phase before the timed ones")->capture_default_str();
  sub.add_option("--threads", opt->threads, "OpenMP / Eigen threads")->capture_default_str();
  sub.add_flag("--json", opt->json, "Print one JSON object instead of tables");
  sub.callback([opt] { run(*opt); });
});

}  // namespace
}  // namespace affctx::apps
