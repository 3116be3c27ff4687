// End to end in about two minutes: train a small AffContext on a tiny synthetic set (category split: the test side
// holds only categories never seen in training), load the exported run as `affctx eval` does, and score the test
// side with the evaluator's protocol. The loss must fall and the mean weighted F-measure must be well above that
// of an all-background prediction (which is exactly 0: no affordance pixel is ever predicted).
#include <gtest/gtest.h>

#include <algorithm>
#include <omp.h>

#include <chrono>
#include <iostream>
#include <numeric>
#include <sstream>

#include "datasets/umd_dataset.h"
#include "eval/protocol.h"
#include "temp_dir.h"
#include "tiny_run.h"
#include "model/trained_model.h"
#include "train/trainer.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

// Mean weighted F-measure over the affordances on `side`, predicting with `model` (or all background when null).
double mean_fmeasure(const Experiment& ex, datasets::Side side, const AffContext* model) {
  datasets::DatasetOptions options = ex.data;
  options.flip = false;
  options.side = side;
  const datasets::UmdDataset data(options);
  eval::ProtocolAccumulator accumulator;
  for (size_t i = 0; i < data.size(); ++i) {
    const datasets::UmdSample sample = data.get(i);
    const datasets::FullResolutionLabels full = data.full_resolution_labels(i);
    eval::EvalImage image;
    image.id = sample.id;
    image.gt_label = full.label;
    if (model) {
      const Tensor input = sample.image.reshape({1, 3, sample.image.size(1), sample.image.size(2)});
      image.pred_label = model->infer(input, sample.scale, full.label.rows, full.label.cols).label;
    } else {
      image.pred_label = cv::Mat::zeros(full.label.size(), CV_8UC1);
    }
    accumulator.add_image(std::move(image));
  }
  const eval::ProtocolTable table = eval::summarise_fmeasure(accumulator.finish(), false);
  return table.average.value_or(0.0);
}

double mean_of(const std::vector<double>& v, size_t from, size_t to) {
  return std::accumulate(v.begin() + from, v.begin() + to, 0.0) / static_cast<double>(to - from);
}

TEST(EndToEnd, TinySyntheticCategorySplitTrainsWellAboveAllBackground) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);  // see test_trainer.cpp: a small network runs faster serial on this machine
  TempDir dir;
  datasets::SynthOptions synth;
  synth.out = (dir / "data").string();
  synth.tools_per_category = 1;
  synth.frames_per_tool = 4;
  synth.seed = 3;
  synth.width = kEndToEndWidth;
  synth.height = kEndToEndHeight;
  synth.contact_sheet = false;
  synth.style = datasets::SynthStyle::kFlat;
  datasets::synthesize_dataset(synth);
  const Experiment ex = load_experiment(tiny_config_path(), end_to_end_overrides(dir / "data", dir / "run"));

  const auto t0 = std::chrono::steady_clock::now();
  std::ostringstream log;
  TrainOptions options;
  options.log = &log;
  const TrainResult result = run_training(ex, options);
  const double train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(result.finished) << log.str();

  const LossTable table = read_loss_log(ex.output_dir / "loss.csv");
  const auto total_column = std::find(table.terms.begin(), table.terms.end(), "total");
  ASSERT_NE(total_column, table.terms.end());
  const std::vector<double>& total = table.values[total_column - table.terms.begin()];
  const size_t n = total.size();
  const double first = mean_of(total, 0, 20), last = mean_of(total, n - 100, n);

  const TrainedModel trained = load_trained_run(ex.output_dir);
  const double test_score = mean_fmeasure(trained.experiment, datasets::Side::kTest, trained.model.get());
  const double train_score = mean_fmeasure(trained.experiment, datasets::Side::kTrain, trained.model.get());
  const double background = mean_fmeasure(trained.experiment, datasets::Side::kTest, nullptr);
  omp_set_num_threads(before);
  std::cout << "end to end: " << n << " iterations in " << train_seconds << " s (" << result.images_per_second
            << " images/s); total loss " << first << " (first 20) -> " << last << " (last 100); mean weighted "
            << "F-measure test side " << test_score << ", train side " << train_score << ", all background "
            << background << "\n";

  EXPECT_LT(last, (1.0 - kEndToEndLossFall) * first);
  EXPECT_EQ(background, 0.0);
  EXPECT_GT(test_score, kEndToEndMinimumTestScore);
  EXPECT_GT(train_score, kEndToEndMinimumTestScore);
}

}  // namespace
}  // namespace affctx::train
