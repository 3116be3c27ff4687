// `affctx infer` end to end on a tiny trained run: one frame and a folder of frames write their files, a depth map
// of another size or a missing one is refused naming the file, and nothing is written for a bad frame. And
// `affctx plan` refuses a --detector-run that is not a class-aware model.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"

namespace affctx::apps {
namespace {

TEST(InferCommand, WritesEachFramesFilesAndRefusesAMismatchedDepth) {
  train::TempDir dir;
  const std::filesystem::path run = train::train_tiny_run(dir / "run", 3, {"model.score_threshold=0"});
  const std::filesystem::path tool = train::tiny_dataset() / "tools" / "knife_01";
  const std::string rgb = (tool / "knife_01_00000001_rgb.jpg").string();

  const testing::Outcome one = testing::run_affctx("infer --run " + run.string() + " --rgb " + rgb + " --out " +
                                                   (dir / "one").string() + " --maps");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_NE(one.output.find("#1 box ["), std::string::npos) << one.output;
  for (const char* f : {"detections.json", "label.png", "overlay.png", "maps/grasp.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / "one" / f)) << f;

  const testing::Outcome all =
      testing::run_affctx("infer --run " + run.string() + " --frames " + tool.string() + " --out " + (dir / "all").string());
  ASSERT_EQ(all.exit_code, 0) << all.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "all" / "knife_01_00000002" / "detections.json")) << all.output;

  const std::filesystem::path small = dir / "small_depth.png";
  cv::imwrite(small.string(), cv::Mat(10, 10, CV_16U, cv::Scalar(700)));
  const testing::Outcome bad = testing::run_affctx("infer --run " + run.string() + " --rgb " + rgb + " --depth " +
                                                   small.string() + " --out " + (dir / "bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("small_depth.png': the depth map (it must match its colour image) is 10x10"),
            std::string::npos) << bad.output;
  const testing::Outcome missing = testing::run_affctx("infer --run " + run.string() + " --rgb " + rgb + " --depth " +
                                                       (dir / "none.png").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("none.png': missing file"), std::string::npos) << missing.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad" / "detections.json")) << "nothing written for a bad frame";
}

TEST(PlanCommand, ADetectorRunThatIsNotClassAwareIsRefusedNamingIt) {
  train::TempDir dir;
  const std::filesystem::path run = train::train_tiny_run(dir / "run", 1, {"model.score_threshold=0"});
  const std::string rgb = (train::tiny_dataset() / "tools" / "knife_01" / "knife_01_00000001_rgb.jpg").string();
  const testing::Outcome r = testing::run_affctx("plan --run " + run.string() + " --rgb " + rgb +
                                                 " --goal \"held ?x\" --detector-run " + run.string() + " --out " +
                                                 (dir / "plan").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("plan: --detector-run " + run.string() + " is not a class-aware model (model.detector: "
                          "classes)"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace affctx::apps
