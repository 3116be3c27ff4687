// `affctx act` as a user runs it, on a rendered frame of the 3D world with its scene JSON (the camera) and a
// prediction given as an `affctx infer` folder (here the frame's ground-truth labels, so the outcome does not hang
// on a trained model): every output is written, and each way it cannot act is a non-zero exit with a message.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/apps/knife_frame.h"
#include "tests/run_affctx.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;

using Frame = affctx::testing::KnifeFrame;

Frame write_frame(const std::string& name) { return affctx::testing::write_knife_frame("act", name); }

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(ActCommand, GraspsTheKnifeAndWritesEveryOutput) {
  const Frame f = write_frame("grasp");
  const fs::path out = f.dir / "out";
  const testing::Outcome r = testing::run_affctx("act --inference " + f.inference.string() + " --rgb " + f.rgb.string() +
                                                 " --do grasp --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("camera: from " + f.scene.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("act: pick on detection #1"), std::string::npos) << r.output;
  for (const char* file : {"act.json", "act.png", "trajectory.jsonl", "inference/detections.json", "inference/overlay.png"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  const nlohmann::json summary = read_json(out / "act.json");
  EXPECT_TRUE(summary.at("ok").get<bool>());
  EXPECT_EQ(summary.at("stage"), "done");
  EXPECT_EQ(summary.at("primitive").at("waypoints").size(), 4u);
  EXPECT_TRUE(summary.at("execution").at("ok").get<bool>());
  std::ifstream lines(out / "trajectory.jsonl");
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) count += !line.empty();
  EXPECT_EQ(count, summary.at("plan").at("samples").get<int>());
  // The grasp lies on the table top (z = 0 in the world, so in the base), a few millimetres up the handle.
  const double z = summary.at("grasp").at("pose").at("position").at(2).get<double>();
  EXPECT_GT(z, 0.0);
  EXPECT_LT(z, 0.06);
}

TEST(ActCommand, SaysWhyItCannotAct) {
  const Frame f = write_frame("fail");
  const std::string base = "act --inference " + f.inference.string() + " --rgb " + f.rgb.string();
  const testing::Outcome contain = testing::run_affctx(base + " --do contain --out " + (f.dir / "contain").string());
  EXPECT_NE(contain.exit_code, 0);
  EXPECT_NE(contain.output.find("stopped at perception: no detection has 50 pixels of contain"), std::string::npos)
      << contain.output;
  EXPECT_EQ(read_json(f.dir / "contain" / "act.json").at("stage"), "perception") << "the summary says so too";
  EXPECT_FALSE(fs::exists(f.dir / "contain" / "trajectory.jsonl")) << "no trajectory for a failed chain";

  const testing::Outcome no_target = testing::run_affctx(base + " --do cut --out " + (f.dir / "cut").string());
  EXPECT_NE(no_target.exit_code, 0);
  EXPECT_NE(no_target.output.find("--do cut needs --target x,y,z"), std::string::npos) << no_target.output;

  const testing::Outcome bad_point = testing::run_affctx(base + " --do cut --target 0.5,0.2 --out " + (f.dir / "x").string());
  EXPECT_NE(bad_point.exit_code, 0);
  EXPECT_NE(bad_point.output.find("expected x,y,z"), std::string::npos) << bad_point.output;

  const testing::Outcome far = testing::run_affctx(base + " --do cut --target 2.5,0,0.1 --out " + (f.dir / "far").string());
  EXPECT_NE(far.exit_code, 0);
  EXPECT_NE(far.output.find("stopped at plan"), std::string::npos) << far.output;

  const fs::path bad_config = f.dir / "arm.yaml";
  std::ofstream(bad_config) << "act:\n  strikes: 3\n  approach_hieght: 0.1\n";
  const testing::Outcome typo = testing::run_affctx(base + " --do grasp --arm " + bad_config.string());
  EXPECT_NE(typo.exit_code, 0);
  EXPECT_NE(typo.output.find("act.approach_hieght: unknown key"), std::string::npos) << typo.output;

  const testing::Outcome no_depth =
      testing::run_affctx("act --inference " + f.inference.string() + " --rgb " + f.rgb.string() + " --depth " +
                          (f.dir / "none.png").string() + " --do grasp");
  EXPECT_NE(no_depth.exit_code, 0);
  EXPECT_NE(no_depth.output.find("none.png': missing file"), std::string::npos) << no_depth.output;
  fs::remove_all(f.dir);
}

}  // namespace
}  // namespace affctx::arm
