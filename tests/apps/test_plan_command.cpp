// `affctx plan` as a user runs it: a rendered knife frame of the 3D world (its ground-truth labels as the
// prediction, a class box from a hand-written detector file) to a plan executed on the simulated arm, a second
// call through the kept state, an unsolvable goal, and the planner alone on the files the first call wrote.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/apps/knife_frame.h"
#include "tests/run_affctx.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;

struct Frame {
  fs::path dir, rgb, inference, classes;
};

// The knife frame, and a class-aware detector's box on it (4 pixels around the knife).
Frame write_frame(const std::string& name) {
  const affctx::testing::KnifeFrame knife = affctx::testing::write_knife_frame("plan", name);
  Frame f{knife.dir, knife.rgb, knife.inference, knife.dir / "classes.json"};
  const Box& t = knife.tight;
  std::ofstream(f.classes) << nlohmann::json::array({{{"class", "knife"},
                                                      {"box", {t[0] - 4, t[1] - 4, t[2] + 4, t[3] + 4}},
                                                      {"score", 0.95}}})
                                  .dump();
  return f;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PlanCommand, PlansExecutesAndKeepsTheState) {
  const Frame f = write_frame("chain");
  const fs::path out = f.dir / "out", state = f.dir / "state.json";
  const std::string base = "plan --inference " + f.inference.string() + " --rgb " + f.rgb.string() +
                           " --detections " + f.classes.string() + " --state " + state.string();
  const testing::Outcome r = testing::run_affctx(base + " --goal \"held knife\" --execute sim --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(pick knife)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cost 1 (validated)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("execute (sim): all 1 steps done"), std::string::npos) << r.output;
  for (const char* file : {"domain.pddl", "problem.pddl", "plan.txt", "state.json", "plan.json", "plan.png",
                           "inference/detections.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_EQ(read_text(out / "plan.txt"), "(pick knife)\n; cost = 1 (unit cost)\n");
  EXPECT_NE(read_text(out / "problem.pddl").find("(has-cut knife)"), std::string::npos);
  const nlohmann::json summary = read_json(out / "plan.json");
  EXPECT_TRUE(summary.at("execution").at("ok").get<bool>()) << summary.dump(1);
  const nlohmann::json kept = read_json(state);
  EXPECT_EQ(kept.at("relations"), nlohmann::json::array({"(held knife)"}));

  // The next call starts from the kept state: the knife is in the hand, so it only needs putting down.
  const testing::Outcome next =
      testing::run_affctx(base + " --goal \"on-table knife\" --out " + (f.dir / "next").string());
  ASSERT_EQ(next.exit_code, 0) << next.output;
  EXPECT_NE(next.output.find("(put-down knife)"), std::string::npos) << next.output;
  EXPECT_EQ(read_json(state).at("relations"), nlohmann::json::array());

  // The planner alone, on the files the first call wrote.
  const fs::path plan_file = f.dir / "alone" / "plan.txt";
  const testing::Outcome alone = testing::run_affctx("plan --domain " + (out / "domain.pddl").string() + " --problem " +
                                                     (out / "problem.pddl").string() + " --search greedy --out " +
                                                     plan_file.string());
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  EXPECT_EQ(read_text(plan_file), "(pick knife)\n; cost = 1 (unit cost)\n");
  fs::remove_all(f.dir);
}

// The kept state is what was executed: with the arm's base 3 m from the table the pick cannot be reached, nothing
// runs, and the state keeps the knife on the table (not the plan's end, the knife in the hand), saying so.
TEST(PlanCommand, KeepsTheExecutedStateWhenExecutionStops) {
  const Frame f = write_frame("stopped");
  const fs::path state = f.dir / "state.json", arm = f.dir / "far.yaml";
  std::ofstream(arm) << "act:\n  world_from_base:\n    translation: [-3, 0, 0]\n";
  const testing::Outcome r = testing::run_affctx(
      "plan --inference " + f.inference.string() + " --rgb " + f.rgb.string() + " --detections " + f.classes.string() +
      " --state " + state.string() + " --arm " + arm.string() + " --goal \"held knife\" --execute sim --out " +
      (f.dir / "out").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("(pick knife)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plan: execution stopped: step 1 (pick knife)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("state keeper: execution stopped before its first step: keeping the state before the plan"),
            std::string::npos)
      << r.output;
  const nlohmann::json kept = read_json(state);
  EXPECT_EQ(kept.at("relations"), nlohmann::json::array()) << kept.dump(1);
  EXPECT_EQ(read_json(f.dir / "out" / "state.json"), kept);
  EXPECT_FALSE(read_json(f.dir / "out" / "plan.json").at("execution").at("ok").get<bool>());
  fs::remove_all(f.dir);
}

TEST(PlanCommand, SaysWhenItCannotPlan) {
  const Frame f = write_frame("fail");
  const std::string base = "plan --inference " + f.inference.string() + " --rgb " + f.rgb.string();
  // Without class boxes the knife is object-1; it has no contain region, so nothing can go into it.
  const testing::Outcome unsolvable = testing::run_affctx(base + " --goal \"in ?x object-1\" --out " + (f.dir / "u").string());
  EXPECT_NE(unsolvable.exit_code, 0);
  EXPECT_NE(unsolvable.output.find("unsolvable"), std::string::npos) << unsolvable.output;
  EXPECT_TRUE(fs::exists(f.dir / "u" / "problem.pddl")) << "the problem is written for inspection";
  EXPECT_FALSE(fs::exists(f.dir / "u" / "plan.txt"));
  // The planner alone on the same files says so too.
  const testing::Outcome alone = testing::run_affctx("plan --domain " + (f.dir / "u" / "domain.pddl").string() +
                                                     " --problem " + (f.dir / "u" / "problem.pddl").string());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.output.find("plan: the problem is unsolvable"), std::string::npos) << alone.output;

  const testing::Outcome unknown = testing::run_affctx(base + " --goal \"held knife\" --out " + (f.dir / "k").string());
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.output.find("no object 'knife' in the scene"), std::string::npos) << unknown.output;

  std::ofstream(f.dir / "bad.pddl") << "(define (domain d)\n  (:predicates (p))\n  (:action a :parameters ()\n"
                                        "   :effect (when (p) (p))))\n";
  const testing::Outcome parse = testing::run_affctx("plan --domain " + (f.dir / "bad.pddl").string() + " --problem " +
                                                     (f.dir / "bad.pddl").string());
  EXPECT_NE(parse.exit_code, 0);
  EXPECT_NE(parse.output.find((f.dir / "bad.pddl").string() + ":4:"), std::string::npos) << parse.output;

  const testing::Outcome no_goal = testing::run_affctx(base + " --out " + (f.dir / "g").string());
  EXPECT_NE(no_goal.exit_code, 0);
  EXPECT_NE(no_goal.output.find("--goal is required"), std::string::npos) << no_goal.output;
  fs::remove_all(f.dir);
}

}  // namespace
}  // namespace affctx::arm

namespace affctx::arm {
namespace {

// The paper's third compound task on rendered table-tops, with their ground truth as the detections: the spoon onto
// the plate, then (in a frame of the same table without the spoon, as detectors miss an object lying on another)
// from the plate into the bowl, through the kept state, each plan run on the simulated arm.
TEST(PlanCommand, TwoPhasesOnATabletopThroughTheKeptState) {
  const fs::path dir = fs::temp_directory_path() / ("affctx_plan_" + std::to_string(::getpid()) + "_tabletop");
  fs::remove_all(dir);
  const std::string scene = "tabletop --seed 3 --elevation 55 --distance 0.8 --truth --out " + dir.string() +
                            " --objects ";
  const std::string plate = "plate@-0.025:0.077:-78.2", bowl = "bowl@-0.007:-0.212:122.3";
  ASSERT_EQ(testing::run_affctx(scene + "spoon@0.188:-0.073:90," + plate + "," + bowl + " --name one").exit_code, 0);
  ASSERT_EQ(testing::run_affctx(scene + plate + "," + bowl + " --name two").exit_code, 0);
  const auto phase = [&](const std::string& name, const std::string& goal) {
    return testing::run_affctx("plan --inference " + (dir / (name + "_truth")).string() + " --detections " +
                               (dir / (name + "_classes.json")).string() + " --rgb " + (dir / (name + "_rgb.jpg")).string() +
                               " --goal \"" + goal + "\" --state " + (dir / "state.json").string() +
                               " --execute sim --out " + (dir / ("plan_" + name)).string());
  };
  const testing::Outcome one = phase("one", "on spoon plate");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_NE(one.output.find("(pick spoon)\n  (place-on spoon plate)\ncost 2"), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("execute (sim): all 2 steps done"), std::string::npos) << one.output;
  const testing::Outcome two = phase("two", "in spoon bowl");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_NE(two.output.find("state keeper: kept: 'spoon' is not in view"), std::string::npos) << two.output;
  EXPECT_NE(two.output.find("(pick-off spoon plate)\n  (place-in spoon bowl)\ncost 2"), std::string::npos) << two.output;
  EXPECT_NE(two.output.find("execute (sim): all 2 steps done"), std::string::npos) << two.output;
  fs::remove_all(dir);
}

// The paper's second compound task: the trowel, not the spoon, scoops the beans. On the table the GCC build draws
// for seed 11 (beans at (-0.067, 0.303)), the grasp the geometry gives reaches the trowel but not the beans with it;
// the same grasp turned half a turn does both, and the execution finds it (it plans the whole plan's motions for
// each combination of turns before running any). Another compiler may draw another table for the same seed (it
// contracts a*b+c into one rounding elsewhere, and one placement test flips), so the beans' position is read from
// what `tabletop` printed.
TEST(PlanCommand, ScoopsTheBeansWithTheTrowelOnATabletop) {
  const fs::path dir = fs::temp_directory_path() / ("affctx_plan_" + std::to_string(::getpid()) + "_scoop");
  fs::remove_all(dir);
  const testing::Outcome scene = testing::run_affctx(
      "tabletop --seed 11 --elevation 55 --distance 0.8 --truth --objects trowel,spoon --props beans --name t --out " +
      dir.string());
  ASSERT_EQ(scene.exit_code, 0) << scene.output;
  std::smatch target;
  ASSERT_TRUE(std::regex_search(scene.output, target,
                                std::regex(R"(scoop target \((-?[0-9.]+), (-?[0-9.]+), (-?[0-9.]+)\) m)")))
      << scene.output;
  // The base stands 0.5 m behind the table's centre (act.world_from_base).
  std::ostringstream beans;
  beans << std::stod(target[1]) + 0.5 << "," << target[2] << "," << target[3];
  const testing::Outcome r = testing::run_affctx(
      "plan --inference " + (dir / "t_truth").string() + " --detections " + (dir / "t_classes.json").string() +
      " --rgb " + (dir / "t_rgb.jpg").string() + " --goal \"scoop beans trowel\" --beans " + beans.str() +
      " --execute sim --out " + (dir / "plan").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(pick trowel)\n  (scoop-with trowel beans)\ncost 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("execute (sim): all 2 steps done"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace affctx::arm
