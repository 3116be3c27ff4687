// A trained network ready for inference: the experiment it was trained with (the run's resolved config.yaml, or a
// config given explicitly) and its exported weights, checked name by name against the network the config builds.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "layers/affcontext.h"
#include "model/experiment.h"

namespace affctx::train {

struct TrainedModel {
  Experiment experiment;
  std::unique_ptr<AffContext> model;  // in inference mode
  std::filesystem::path weights;
};

// From a run folder: DIR/config.yaml and DIR/weights.h5 (or, when the run has not finished, its newest
// checkpoint). Throws std::runtime_error naming the missing file.
TrainedModel load_trained_run(const std::filesystem::path& run_dir, const std::vector<std::string>& overrides = {});

// From explicit files: a config (with bases and overrides) and a weights file (final export or checkpoint).
TrainedModel load_trained_model(const std::filesystem::path& config, const std::filesystem::path& weights,
                                const std::vector<std::string>& overrides = {});

}  // namespace affctx::train
