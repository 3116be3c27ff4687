// What the trainer tests train on: a tiny synthetic UMD dataset (17 categories x 1 tool x a few frames at
// 160x120, written once per test program and removed at exit) and overrides that shrink configs/affcontext_cpu.yaml
// to a network that trains in tens of milliseconds per iteration.
#pragma once

#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "synth/synth.h"
#include "model/experiment.h"
#include "train/loss_log.h"
#include "train/trainer.h"

namespace affctx::train {

inline constexpr int kTinyWidth = 160, kTinyHeight = 120;

// Root of a synthetic dataset with 2 frames of one tool per category, generated on first use into the system
// temp folder; it lives until the test program exits.
// Writes that dataset into `root`.
inline void write_tiny_dataset(const std::filesystem::path& root) {
  datasets::SynthOptions options;
  options.out = root.string();
  options.tools_per_category = 1;
  options.frames_per_tool = 2;
  options.seed = 3;
  options.width = kTinyWidth;
  options.height = kTinyHeight;
  options.contact_sheet = false;
  datasets::synthesize_dataset(options);
}

inline const std::filesystem::path& tiny_dataset() {
  struct Dataset {
    std::filesystem::path root;
    Dataset() {
      root = std::filesystem::temp_directory_path() / ("affctx_tiny_umd_" + std::to_string(::getpid()));
      std::filesystem::remove_all(root);
      write_tiny_dataset(root);
    }
    ~Dataset() {
      std::error_code ignored;
      std::filesystem::remove_all(root, ignored);
    }
  };
  static const Dataset dataset;
  return dataset.root;
}

inline std::string tiny_config_path() { return AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml"; }

// The network and schedule of the loop tests: width 1/8 VGG (8..64 channels), 32-wide heads, 16/8 mask channels,
// 64-pixel shorter side; a constant learning rate after a short warm-up, clipping on, no flips.
inline std::vector<std::string> tiny_overrides(const std::filesystem::path& out, int64_t iterations,
                                               const std::filesystem::path& data = tiny_dataset()) {
  return {"data.root=" + data.string(),
          "data.frame_size=[" + std::to_string(kTinyWidth) + ", " + std::to_string(kTinyHeight) + "]",
          "data.shorter_side=64",
          "data.max_side=96",
          "data.flip=false",
          "data.object_zoom=0",  // one sample per frame: the schedule tests count epochs of 16
          "data.prefetch=2",
          "data.cache_dir=",
          "model.backbone_width=0.125",
          "model.rpn_channels=32",
          "model.anchor_scales=[2, 4]",
          "model.rpn_batch=64",
          "model.rpn_pre_nms_train=300",
          "model.rpn_post_nms_train=50",
          "model.rpn_pre_nms_test=200",
          "model.rpn_post_nms_test=20",
          "model.rois_per_image=16",
          "model.fc_dim=32",
          "model.mask_channels=16",
          "model.mask_fine_channels=8",
          "model.deconv3=[2, 2, 0]",
          "solver.iterations=" + std::to_string(iterations),
          "solver.warmup_iterations=5",
          "checkpoint.interval=1000000",
          "log.interval=1000000",
          "output_dir=" + out.string()};
}

inline Experiment tiny_experiment(const std::filesystem::path& out, int64_t iterations,
                                  const std::vector<std::string>& extra = {}) {
  std::vector<std::string> overrides = tiny_overrides(out, iterations);
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_experiment(tiny_config_path(), overrides);
}

// A run folder in `out` of the tiny network trained `iterations` iterations with the `extra` overrides, without
// output: for the tests that need a trained run to predict, evaluate or infer with.
inline std::filesystem::path train_tiny_run(const std::filesystem::path& out, int64_t iterations,
                                            const std::vector<std::string>& extra = {}) {
  TrainOptions options;
  std::ostringstream quiet;
  options.log = &quiet;
  run_training(tiny_experiment(out, iterations, extra), options);
  return out;
}

// The end-to-end run (test_end_to_end.cpp): the Obj-wise variant of the CPU-scale network as shipped (320x240
// input, without the zoom), on a 320x240 synthetic set of the flat style (a 1000-iteration run learns that world
// reliably; on the 3D world the score of so short a run swings with the seed: 0.01-0.14) of 4 frames per tool with flips; only the proposal counts are cut (one object
// per frame) and dropout is off. Measured here: 1000 iterations, total loss 6.6 (first 20) -> 2.9 (last 100),
// test-side mean weighted F-measure 0.14 (grasp 0.40, contain 0.59), against 0 for all background.
inline constexpr int kEndToEndWidth = 320, kEndToEndHeight = 240;
inline constexpr int64_t kEndToEndIterations = 1000;
inline constexpr double kEndToEndMinimumTestScore = 0.05;
inline constexpr double kEndToEndLossFall = 0.2;  // the last 100 iterations' mean total loss is >= 20% lower
inline std::vector<std::string> end_to_end_overrides(const std::filesystem::path& data, const std::filesystem::path& out) {
  return {"data.root=" + data.string(),
          "data.frame_size=[" + std::to_string(kEndToEndWidth) + ", " + std::to_string(kEndToEndHeight) + "]",
          "data.cache_dir=",
          "data.prefetch=2",
          "data.object_zoom=0",
          "eval.zoom=0",
          "model.attention=false",
          "model.attribute=false",
          "model.rpn_pre_nms_train=300",
          "model.rpn_post_nms_train=50",
          "model.rpn_pre_nms_test=200",
          "model.rpn_post_nms_test=20",
          "model.dropout=0",
          "solver.iterations=" + std::to_string(kEndToEndIterations),
          "solver.warmup_iterations=50",
          "solver.lr_step_epochs=1000",
          "checkpoint.interval=1000000",
          "log.interval=1000000",
          "output_dir=" + out.string()};
}

// Loss-log rows without the time column (which differs between runs by nature): iteration, terms, lr.
inline std::vector<std::vector<double>> loss_rows(const std::filesystem::path& csv) {
  const LossTable table = read_loss_log(csv);
  std::vector<std::vector<double>> rows;
  for (size_t i = 0; i < table.iterations.size(); ++i) {
    std::vector<double> row{static_cast<double>(table.iterations[i])};
    for (const auto& column : table.values) row.push_back(column[i]);
    row.push_back(table.lr[i]);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace affctx::train
