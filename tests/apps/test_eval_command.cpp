// `affctx eval` as users run it: the gallery is on by default and says where it is; --no-gallery and the config's
// eval.gallery turn it off, and an evaluation without one removes the gallery of an earlier evaluation.
#include <gtest/gtest.h>

#include <string>

#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

using testing::Outcome;
using testing::quoted;
using testing::run_affctx;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(EvalCommand, WritesTheGalleryUnlessTurnedOff) {
  TempDir dir;
  const fs::path run = train_tiny_run(dir / "run", 3, {"model.score_threshold=0"});
  const fs::path gallery = run / "eval" / "gallery.json";
  const std::string eval = "eval --run " + quoted(run.string()) + " --limit 6 --overlays 0 --workers 1";

  const Outcome on = run_affctx(eval);
  ASSERT_EQ(on.exit_code, 0) << on.output;
  EXPECT_TRUE(contains(on.output, "gallery: " + gallery.string() + " (")) << on.output;
  EXPECT_TRUE(fs::exists(gallery));
  EXPECT_TRUE(fs::is_directory(run / "eval" / "gallery"));

  const Outcome off_in_config = run_affctx(eval + " --set eval.gallery=false");
  ASSERT_EQ(off_in_config.exit_code, 0) << off_in_config.output;
  EXPECT_TRUE(contains(off_in_config.output, "gallery: off; removed the earlier " + gallery.string()))
      << off_in_config.output;
  EXPECT_FALSE(fs::exists(gallery));
  EXPECT_FALSE(fs::exists(run / "eval" / "gallery"));

  ASSERT_EQ(run_affctx(eval).exit_code, 0);
  ASSERT_TRUE(fs::exists(gallery));
  const Outcome off = run_affctx(eval + " --no-gallery");
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_FALSE(fs::exists(gallery));
  EXPECT_FALSE(fs::exists(run / "eval" / "gallery"));
  EXPECT_TRUE(fs::exists(run / "eval" / "scores.json"));
}

}  // namespace
}  // namespace affctx::train
