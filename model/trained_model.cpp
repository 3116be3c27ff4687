#include "model/trained_model.h"

#include <stdexcept>

#include "model/checkpoint.h"
#include "model/weights_io.h"

namespace affctx::train {

TrainedModel load_trained_model(const std::filesystem::path& config, const std::filesystem::path& weights,
                                const std::vector<std::string>& overrides) {
  if (!std::filesystem::exists(weights)) throw std::runtime_error(weights.string() + ": no such weights file");
  TrainedModel out;
  out.experiment = load_experiment(config, overrides);
  Rng init_rng(out.experiment.seed);  // overwritten by the weights; only the shapes matter
  out.model = std::make_unique<AffContext>(out.experiment.model, init_rng);
  load_parameters(weights, out.model->named_parameters());
  out.model->train(false);
  out.weights = weights;
  return out;
}

TrainedModel load_trained_run(const std::filesystem::path& run_dir, const std::vector<std::string>& overrides) {
  const std::filesystem::path config = run_dir / "config.yaml";
  if (!std::filesystem::exists(config))
    throw std::runtime_error(config.string() + ": not found (is " + run_dir.string() + " a training run folder?)");
  std::filesystem::path weights = run_dir / "weights.h5";
  if (!std::filesystem::exists(weights)) {
    const std::vector<std::filesystem::path> checkpoints = CheckpointDir(run_dir).list();
    if (checkpoints.empty())
      throw std::runtime_error(weights.string() + ": not found, and the run has no checkpoint either");
    weights = checkpoints.back();
  }
  TrainedModel out = load_trained_model(config, weights, overrides);
  // The run folder is where results belong, whatever output_dir the saved config names.
  out.experiment.output_dir = run_dir;
  return out;
}

}  // namespace affctx::train
