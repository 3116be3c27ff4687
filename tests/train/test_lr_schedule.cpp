#include <gtest/gtest.h>

#include "train/lr_schedule.h"

namespace affctx {
namespace train {
namespace {

TEST(StepSchedule, DividesByGammaEveryStep) {
  StepSchedule schedule({0.001, 0.1, 100, 0, 0.1});
  EXPECT_DOUBLE_EQ(schedule.lr_at(0), 0.001);
  EXPECT_DOUBLE_EQ(schedule.lr_at(99), 0.001);
  EXPECT_NEAR(schedule.lr_at(100), 0.0001, 1e-15);
  EXPECT_NEAR(schedule.lr_at(250), 0.00001, 1e-16);
}

TEST(StepSchedule, ZeroStepMeansConstant) {
  StepSchedule schedule({0.01, 0.1, 0, 0, 0.1});
  EXPECT_DOUBLE_EQ(schedule.lr_at(1000000), 0.01);
}

TEST(StepSchedule, LinearWarmupRisesToTheScheduledRate) {
  StepSchedule schedule({0.01, 0.1, 1000, 10, 0.1});
  EXPECT_NEAR(schedule.lr_at(0), 0.001, 1e-12);
  EXPECT_NEAR(schedule.lr_at(5), 0.01 * (0.1 + 0.9 * 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(schedule.lr_at(10), 0.01);
  EXPECT_DOUBLE_EQ(schedule.lr_at(999), 0.01);
  EXPECT_NEAR(schedule.lr_at(1000), 0.001, 1e-12);
}

TEST(StepSchedule, RejectsBadOptions) {
  EXPECT_THROW(StepSchedule({0.0, 0.1, 10, 0, 0.1}), std::invalid_argument);
  EXPECT_THROW(StepSchedule({0.1, 0.1, -1, 0, 0.1}), std::invalid_argument);
  EXPECT_THROW(StepSchedule({0.1, 0.1, 10, 5, 0.0}), std::invalid_argument);
  EXPECT_THROW(StepSchedule({0.1, 0.1, 10, 0, 0.1}).lr_at(-1), std::invalid_argument);
}

}  // namespace
}  // namespace train
}  // namespace affctx
