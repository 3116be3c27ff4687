// Data-parallel training on two ranks (ctest runs this program under `mpirun -np 2`): two ranks of one image
// compute the gradients and, after several iterations, the parameters of one process with two images per
// iteration in the same order; the replicas stay bit-identical; an exception or a NaN on one rank stops every
// rank with a message naming it (no hang) and leaves the last checkpoint intact; a run stopped on two ranks resumes
// exactly on two and re-sharded on one. Run without mpirun it is one rank, and the two-rank tests say so and skip.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "synth/synth.h"
#include "model/checkpoint.h"
#include "train/distributed.h"
#include "train/trainer.h"
#include "model/weights_io.h"
#include "tests/train/tiny_run.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

const Communicator& world() { return Communicator::world(); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A folder every rank sees: rank 0 names it (its pid) and makes it, the others are told its name.
fs::path shared_folder(const std::string& name) {
  std::string path;
  if (world().is_root()) {
    path = (fs::temp_directory_path() / ("affctx_dist_" + std::to_string(::getpid()) + "_" + name)).string();
    fs::remove_all(path);
    fs::create_directories(path);
  }
  path = world().broadcast(path, 0);
  world().barrier();
  return path;
}

// The tiny synthetic dataset of the trainer tests, written once by rank 0 for every rank.
const fs::path& dataset() {
  static const fs::path root = [] {
    const fs::path folder = shared_folder("data");
    if (world().is_root()) write_tiny_dataset(folder / "umd");
    world().barrier();
    return folder / "umd";
  }();
  return root;
}

Experiment experiment(const fs::path& out, int64_t iterations, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> overrides = tiny_overrides(out, iterations, dataset());
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return load_experiment(tiny_config_path(), overrides);
}

// Every trainable gradient of one iteration, flattened in parameter order.
using Gradients = std::vector<std::vector<float>>;
void record(const std::vector<NamedParameter>& params, Gradients* out) {
  std::vector<float> flat;
  for (const NamedParameter& p : params) {
    const Tensor& g = p.second.grad();
    if (g.defined()) flat.insert(flat.end(), g.data(), g.data() + g.numel());
  }
  out->push_back(std::move(flat));
}

TrainResult train(const Experiment& ex, TrainOptions options, const Communicator& comm = world()) {
  std::ostringstream sink;
  options.log = &sink;
  options.comm = &comm;
  return run_training(ex, options);
}

double max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(static_cast<double>(a[i]) - b[i]));
  return worst;
}

std::vector<float> flat_weights(const fs::path& file) {
  std::vector<float> flat;
  for (const auto& [name, t] : read_weights(file).tensors) flat.insert(flat.end(), t.data(), t.data() + t.numel());
  return flat;
}

#define REQUIRE_TWO_RANKS()                                                                     \
  if (world().size() != 2) GTEST_SKIP() << "needs exactly two ranks (ctest runs it under mpirun -np 2)"

TEST(DataParallel, TwoRanksOfOneImageEqualOneProcessOfTwoImages) {
  REQUIRE_TWO_RANKS();
  const fs::path dir = shared_folder("equal");
  constexpr int64_t kIterations = 6;  // of two images each: 12 images
  // Two ranks, one image each; the digest of the parameters compared over the ranks at every iteration.
  Gradients two_ranks;
  int64_t differing_replicas = 0;
  TrainOptions options;
  options.after_gradients = [&](int64_t, const std::vector<NamedParameter>& params) {
    record(params, &two_ranks);
    const auto [lowest, highest] = world().min_max(static_cast<int64_t>(parameter_digest(params)));
    differing_replicas += lowest != highest;
  };
  const TrainResult r = train(experiment(dir / "ranks", 2 * kIterations), options);
  EXPECT_EQ(r.iterations, kIterations);
  EXPECT_EQ(r.effective_batch, 2);
  EXPECT_EQ(differing_replicas, 0);
  EXPECT_EQ(two_ranks.size(), static_cast<size_t>(kIterations));
  // Rank 0 alone, two images per iteration (gradient accumulation) in the same order.
  if (world().is_root()) {
    Gradients one_process;
    TrainOptions alone;
    alone.after_gradients = [&](int64_t, const std::vector<NamedParameter>& params) { record(params, &one_process); };
    const TrainResult s = train(experiment(dir / "alone", 2 * kIterations, {"solver.ims_per_batch=2"}), alone,
                                Communicator::self());
    EXPECT_EQ(s.iterations, kIterations);
    ASSERT_EQ(one_process.size(), two_ranks.size());
    for (size_t i = 0; i < two_ranks.size(); ++i)
      EXPECT_LE(max_difference(two_ranks[i], one_process[i]), 1e-5) << "gradients of iteration " << i + 1;
    EXPECT_LE(max_difference(flat_weights(dir / "ranks" / "weights.h5"), flat_weights(dir / "alone" / "weights.h5")),
              1e-5);
  }
  world().barrier();
}

TEST(DataParallel, ANanOnOneRankStopsEveryRankAndKeepsTheLastCheckpoint) {
  REQUIRE_TWO_RANKS();
  const fs::path dir = shared_folder("nan");
  TrainOptions options;
  options.before_step = [](int64_t iteration, std::vector<datasets::UmdSample>& images) {
    if (world().rank() == 1 && iteration == 3) images[0].image.data()[0] = std::nanf("");
  };
  std::string message;
  try {
    train(experiment(dir / "run", 20, {"checkpoint.interval=2"}), options);
  } catch (const RanksAgreedError& e) {
    message = e.what();
  }
  EXPECT_TRUE(contains(message, "rank 1 of 2")) << message;
  EXPECT_TRUE(contains(message, "NaN") || contains(message, "non-finite") || contains(message, "nan")) << message;
  EXPECT_TRUE(contains(message, "iteration 3")) << message;
  world().barrier();
  const std::optional<Checkpoint> last = CheckpointDir(dir / "run").load_latest(nullptr);
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->iteration, 2);
}

TEST(DataParallel, AnExceptionOnOneRankStopsEveryRankNamingIt) {
  REQUIRE_TWO_RANKS();
  const fs::path dir = shared_folder("throw");
  TrainOptions options;
  options.before_step = [](int64_t iteration, std::vector<datasets::UmdSample>&) {
    if (world().rank() == 0 && iteration == 2) throw std::runtime_error("injected failure");
  };
  std::string message;
  try {
    train(experiment(dir / "run", 20), options);
  } catch (const RanksAgreedError& e) {
    message = e.what();
  }
  EXPECT_TRUE(contains(message, "rank 0 of 2: injected failure (iteration 2)")) << message;
}

TEST(DataParallel, AStoppedRunResumesExactlyOnTwoRanksAndReshardedOnOne) {
  REQUIRE_TWO_RANKS();
  const fs::path dir = shared_folder("resume");
  const Experiment whole = experiment(dir / "whole", 16);
  EXPECT_EQ(train(whole, {}).iterations, 8);
  // Two ranks: 3 iterations, then the rest on two ranks again: the same weights as the uninterrupted run.
  const Experiment split = experiment(dir / "split", 16);
  TrainOptions first;
  first.stop_after = 3;
  EXPECT_EQ(train(split, first).iterations, 3);
  TrainOptions rest;
  rest.resume = true;
  const TrainResult r = train(split, rest);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.iterations, 8);
  if (world().is_root())
    EXPECT_EQ(max_difference(flat_weights(dir / "whole" / "weights.h5"), flat_weights(dir / "split" / "weights.h5")),
              0.0);
  // Two ranks for 3 iterations (6 images), then one process: the remaining 10 images, one per iteration.
  const Experiment moved = experiment(dir / "moved", 16);
  EXPECT_EQ(train(moved, first).iterations, 3);
  if (world().is_root()) {
    const TrainResult alone = train(moved, rest, Communicator::self());
    EXPECT_TRUE(alone.finished);
    EXPECT_EQ(alone.iterations, 3 + 10);
    EXPECT_EQ(alone.images, 10);
  }
  world().barrier();
}

TEST(DataParallel, AnEpochShorterThanTheBatchIsAClearError) {
  const fs::path dir = shared_folder("batch");
  try {
    train(experiment(dir / "run", 4, {"solver.ims_per_batch=1000"}), {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "fewer than the effective batch")) << e.what();
  }
}

// The setup's agreement: the same error on every rank is reported once (by rank 0), differing ones by each rank
// that saw one, and every rank throws, so that none is left waiting in a collective.
TEST(Agreement, AnErrorOnAnyRankStopsEveryRankAndIsReportedOncePerCause) {
  REQUIRE_TWO_RANKS();
  const auto outcome = [](const std::string& error) -> std::optional<RanksAgreedError> {
    try {
      agree_on_error(world(), error);
    } catch (const RanksAgreedError& e) {
      return e;
    }
    return std::nullopt;
  };
  EXPECT_FALSE(outcome("").has_value());

  const std::optional<RanksAgreedError> same = outcome("no dataset");
  ASSERT_TRUE(same.has_value());
  EXPECT_STREQ(same->what(), "error on every rank (2 ranks): no dataset");
  EXPECT_EQ(same->reported_here(), world().is_root());

  const std::optional<RanksAgreedError> one = outcome(world().rank() == 1 ? "only here" : "");
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->reported_here(), world().rank() == 1);
  // Rank 0 stops too, naming the rank that will say why.
  EXPECT_EQ(std::string(one->what()).rfind("error on rank 1 of 2: ", 0), 0u) << one->what();
  if (world().rank() == 1) {
    EXPECT_STREQ(one->what(), "error on rank 1 of 2: only here");
  }

  const std::optional<RanksAgreedError> each = outcome("mine is " + std::to_string(world().rank()));
  ASSERT_TRUE(each.has_value());
  EXPECT_TRUE(each->reported_here());
  EXPECT_EQ(std::string(each->what()), "error on rank " + std::to_string(world().rank()) + " of 2: mine is " +
                                           std::to_string(world().rank()));
}

TEST(Agreement, OnOneProcessTheErrorPropagatesAsItWasThrown) {
  EXPECT_THROW(run_agreed(Communicator::self(), [] { throw std::invalid_argument("as it was"); }),
               std::invalid_argument);
  EXPECT_NO_THROW(run_agreed(Communicator::self(), [] {}));
}

TEST(GradientAverager, BucketsInReverseOrderAndLeavesGradientsAloneOnOneRank) {
  std::vector<NamedParameter> params;
  for (int k = 0; k < 4; ++k) {
    Variable v(Tensor(Shape{1000}), true);
    if (k != 2) {
      Tensor g(Shape{1000});
      for (int i = 0; i < 1000; ++i) g.data()[i] = static_cast<float>(k * 1000 + i);
      v.mutable_grad() = g;
    }
    params.emplace_back("p" + std::to_string(k), v);
  }
  GradientAverager averager(params, 2000 * sizeof(float));  // two parameters a bucket
  EXPECT_EQ(averager.buckets(), 2u);
  EXPECT_EQ(averager.defined_flags(), (std::vector<int64_t>{1, 1, 0, 1}));
  averager.sum(Communicator::self(), {1, 1, 1, 1});  // defined elsewhere: zeros here
  ASSERT_TRUE(params[2].second.grad().defined());
  EXPECT_EQ(params[2].second.grad().data()[5], 0.f);
  EXPECT_EQ(params[3].second.grad().data()[7], 3007.f);
}

}  // namespace
}  // namespace affctx::train

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  affctx::train::DistributedSession session;
  omp_set_num_threads(1);  // two ranks on two cores
  // The job fails when a test failed on any rank (each rank prints its own report).
  int64_t failed = RUN_ALL_TESTS();
  affctx::train::Communicator::world().allreduce_max(&failed, 1);
  return static_cast<int>(failed);
}
