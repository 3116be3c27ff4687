// The symbolic layer on hand-made detections: the shipped domain, problems and goals from scenes, the paper's four
// compound tasks planned optimally (lengths asserted), both two-phase tasks through the state keeper, an
// unsolvable goal, association of class boxes, and the kept state's file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "planning/association.h"
#include "planning/state_keeper.h"
#include "planning/symbolic_scene.h"
#include "planning/task_planning.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;

SceneObject item(const std::string& name, std::initializer_list<int> affordances, const Eigen::Vector3d& at,
                 int detection) {
  SceneObject o;
  o.name = name;
  o.category = name;
  for (int id : affordances) o.affordances[id - 1] = true;
  o.position = at;
  o.detection = detection;
  return o;
}

SceneObject knife(const Eigen::Vector3d& at = {0.5, 0.1, 0.01}, int d = 0) { return item("knife", {kGrasp, kCut}, at, d); }
SceneObject spoon(const Eigen::Vector3d& at = {0.5, -0.1, 0.01}, int d = 1) { return item("spoon", {kGrasp, kScoop}, at, d); }
SceneObject bowl(const Eigen::Vector3d& at = {0.4, 0.2, 0.03}, int d = 2) { return item("bowl", {kContain, kWrapGrasp}, at, d); }
SceneObject cup(const Eigen::Vector3d& at = {0.4, -0.2, 0.04}, int d = 3) { return item("cup", {kContain, kWrapGrasp}, at, d); }
SceneObject plate(const Eigen::Vector3d& at = {0.6, 0.0, 0.01}, int d = 4) { return item("plate", {kSupport}, at, d); }
SceneObject trowel(const Eigen::Vector3d& at = {0.6, 0.2, 0.01}, int d = 5) { return item("trowel", {kGrasp, kScoop}, at, d); }

PlanningResult solve(const SymbolicScene& scene, const std::string& goal,
                     pddl::Algorithm algorithm = pddl::Algorithm::kAstarHmax) {
  const pddl::Problem problem = pddl::parse_problem(problem_pddl(scene, goal_to_pddl(goal, scene)), affordance_domain());
  PlannerOptions options;
  options.search.algorithm = algorithm;
  return plan_problem(affordance_domain(), problem, "", "", options);
}

std::vector<std::string> steps(const PlanningResult& r) {
  std::vector<std::string> s;
  for (const auto& step : r.search.plan.steps) s.push_back(step.text());
  return s;
}

TEST(TaskPlanning, TheShippedDomainParsesAndNamesTheAffordances) {
  const pddl::Domain& d = affordance_domain();
  EXPECT_EQ(d.name, "affordance");
  std::set<std::string> actions;
  for (const auto& a : d.actions) actions.insert(a.name);
  for (const char* a : {"pick", "pick-from", "pick-off", "place-in", "place-on", "put-down", "pound-with", "cut-with",
                        "scoop-with"})
    EXPECT_TRUE(actions.count(a)) << a;
  std::set<std::string> predicates;
  for (const auto& p : d.predicates) predicates.insert(p.name);
  for (int id = 1; id <= affctx::kNumAffordances; ++id)
    EXPECT_TRUE(predicates.count("has-" + affctx::affordance_names()[id])) << id;
  for (const auto& c : datasets::umd_categories()) EXPECT_TRUE(predicates.count("is-" + c.name)) << c.name;
}

TEST(TaskPlanning, InitialStateFromTheScene) {
  SymbolicScene scene;
  scene.objects = {knife(), bowl()};
  add_prop(scene, "peg", {0.5, 0, 0});
  scene.relations.push_back({"in", {"knife", "bowl"}});
  std::set<std::string> init;
  for (const auto& a : initial_state(scene)) init.insert(a.text());
  for (const char* f : {"(has-grasp knife)", "(has-cut knife)", "(is-knife knife)", "(in knife bowl)", "(empty knife)",
                        "(on-table bowl)", "(has-contain bowl)", "(is-peg peg)", "(hand-empty)"})
    EXPECT_TRUE(init.count(f)) << f;
  EXPECT_FALSE(init.count("(on-table knife)")) << "it is in the bowl";
  EXPECT_FALSE(init.count("(empty bowl)")) << "the knife is in it";
}

TEST(TaskPlanning, GoalLanguage) {
  SymbolicScene scene;
  scene.objects = {knife(), bowl(), item("hammer", {kGrasp, kPound}, {0.5, 0, 0}, 2)};
  add_prop(scene, "peg", {0.5, 0.3, 0});
  EXPECT_EQ(goal_to_pddl("in knife bowl", scene), "(in knife bowl)");
  EXPECT_EQ(goal_to_pddl("in ?x ?c", scene), "(exists (?c - item ?x - item) (in ?x ?c))");
  EXPECT_EQ(goal_to_pddl("pound peg hammer", scene), "(pounded peg hammer)");
  EXPECT_EQ(goal_to_pddl("pound hammer", scene), "(pounded peg hammer)");
  EXPECT_EQ(goal_to_pddl("pound", scene), "(exists (?tool1 - item) (pounded peg ?tool1))");
  EXPECT_EQ(goal_to_pddl("held knife, on-table bowl", scene), "(and (held knife) (on-table bowl))");
  EXPECT_EQ(goal_to_pddl("held knife and on-table bowl", scene), "(and (held knife) (on-table bowl))");
  EXPECT_EQ(goal_to_pddl("  (held knife)", scene), "(held knife)");
  EXPECT_THROW(goal_to_pddl("in spoon bowl", scene), std::invalid_argument);  // no spoon
  EXPECT_THROW(goal_to_pddl("in knife", scene), std::invalid_argument);       // one name short
  EXPECT_THROW(goal_to_pddl("throw knife", scene), std::invalid_argument);
  EXPECT_THROW(goal_to_pddl("cut", scene), std::invalid_argument);            // no string
  EXPECT_THROW(goal_to_pddl("", scene), std::invalid_argument);
}

// Task 1: the knife into the bowl, the spoon a nuisance.
TEST(TaskPlanning, KnifeIntoBowlWithASpoonBeside) {
  SymbolicScene scene;
  scene.objects = {knife(), spoon(), bowl()};
  const PlanningResult r = solve(scene, "in knife bowl");
  ASSERT_EQ(r.search.status, pddl::SearchStatus::kSolved) << r.search.message;
  EXPECT_EQ(steps(r), (std::vector<std::string>{"(pick knife)", "(place-in knife bowl)"}));
  EXPECT_TRUE(r.validation.valid);
  const PlanningResult spoon_in = solve(scene, "in spoon bowl");
  EXPECT_EQ(steps(spoon_in), (std::vector<std::string>{"(pick spoon)", "(place-in spoon bowl)"}));
}

// Task 2: the trowel (or the spoon) scoops the beans.
TEST(TaskPlanning, ChosenToolScoopsTheBeans) {
  SymbolicScene scene;
  scene.objects = {trowel(), spoon()};
  add_prop(scene, "beans", {0.55, 0, 0.02});
  const PlanningResult r = solve(scene, "scoop beans trowel");
  ASSERT_EQ(r.search.status, pddl::SearchStatus::kSolved);
  EXPECT_EQ(steps(r), (std::vector<std::string>{"(pick trowel)", "(scoop-with trowel beans)"}));
  const PlanningResult any = solve(scene, "scoop beans");
  ASSERT_EQ(any.search.status, pddl::SearchStatus::kSolved);
  EXPECT_EQ(any.search.plan.cost(), 2u);
}

// Task 3, two phases: the spoon onto the plate; later, in a frame that misses the spoon on the plate, into the bowl.
TEST(TaskPlanning, SpoonOnPlateThenIntoBowlThroughTheStateKeeper) {
  SymbolicScene first;
  first.objects = {spoon({0.5, -0.1, 0.01}, 0), plate({0.6, 0, 0.01}, 1), bowl({0.4, 0.2, 0.03}, 2)};
  const PlanningResult r1 = solve(first, "on spoon plate");
  ASSERT_EQ(r1.search.status, pddl::SearchStatus::kSolved);
  EXPECT_EQ(steps(r1), (std::vector<std::string>{"(pick spoon)", "(place-on spoon plate)"}));
  const KeptState kept = keep_state(first, r1.validation.final_state, {{"spoon", {{0.6, 0, 0.02}, std::nullopt}}});
  ASSERT_NE(std::find(kept.relations.begin(), kept.relations.end(), pddl::Atom{"on", {"spoon", "plate"}}),
            kept.relations.end());

  // The second frame sees the plate and the bowl only (the spoon lies on the plate, missed).
  SymbolicScene second;
  second.objects = {plate({0.601, 0.002, 0.01}, 0), bowl({0.402, 0.199, 0.03}, 1)};
  const MergeResult merged = merge_kept_state(second, kept);
  ASSERT_NE(merged.scene.find("spoon"), nullptr);
  EXPECT_EQ(merged.scene.find("spoon")->detection, -1) << "kept, not seen";
  const PlanningResult r2 = solve(merged.scene, "in spoon bowl");
  ASSERT_EQ(r2.search.status, pddl::SearchStatus::kSolved);
  // The kept fact (on spoon plate) is what lets the plan take it off the plate.
  EXPECT_EQ(steps(r2), (std::vector<std::string>{"(pick-off spoon plate)", "(place-in spoon bowl)"}));
  bool reported = false;
  for (const auto& line : merged.report) reported = reported || line.find("'spoon' is not in view") != std::string::npos;
  EXPECT_TRUE(reported);

  // Without the kept state the spoon is unknown: the goal names an object the scene lacks.
  EXPECT_THROW(solve(second, "in spoon bowl"), std::invalid_argument);
}

// Task 4, two phases: two objects into two empty containers, one per container; the second must use the still-empty one.
TEST(TaskPlanning, TwoObjectsIntoTwoContainersThroughTheStateKeeper) {
  SymbolicScene first;
  first.objects = {knife({0.5, 0.1, 0.01}, 0), spoon({0.5, -0.1, 0.01}, 1), bowl({0.4, 0.2, 0.03}, 2),
                   cup({0.4, -0.2, 0.04}, 3)};
  const PlanningResult r1 = solve(first, "in knife ?c");
  ASSERT_EQ(r1.search.status, pddl::SearchStatus::kSolved);
  ASSERT_EQ(r1.search.plan.cost(), 2u);
  const std::string used = r1.search.plan.steps[1].args[1];
  ASSERT_TRUE(used == "bowl" || used == "cup") << used;
  const std::string other = used == "bowl" ? "cup" : "bowl";
  const KeptState kept = keep_state(first, r1.validation.final_state);

  // The next frame misses the knife inside its container.
  SymbolicScene second;
  for (const auto& o : first.objects)
    if (o.name != "knife") second.objects.push_back(o);
  const MergeResult merged = merge_kept_state(second, kept);
  const PlanningResult r2 = solve(merged.scene, "in spoon ?c");
  ASSERT_EQ(r2.search.status, pddl::SearchStatus::kSolved);
  EXPECT_EQ(steps(r2), (std::vector<std::string>{"(pick spoon)", "(place-in spoon " + other + ")"}));
  // Greedy search finds a plan of the same length here.
  const PlanningResult greedy = solve(merged.scene, "in spoon ?c", pddl::Algorithm::kGreedyHff);
  ASSERT_EQ(greedy.search.status, pddl::SearchStatus::kSolved);
  EXPECT_EQ(greedy.search.plan.steps.back().args[1], other);
}

TEST(TaskPlanning, PoundAndCutNeedTheRightTool) {
  SymbolicScene scene;
  scene.objects = {knife(), item("hammer", {kGrasp, kPound}, {0.5, 0.3, 0.02}, 1)};
  add_prop(scene, "peg", {0.6, 0, 0.05});
  add_prop(scene, "string", {0.6, 0.2, 0.05});
  const PlanningResult both = solve(scene, "pound peg, cut string");
  ASSERT_EQ(both.search.status, pddl::SearchStatus::kSolved);
  // Pick one tool, use it, put it down, pick the other, use it.
  EXPECT_EQ(both.search.plan.cost(), 5u);
  const PlanningResult wrong = solve(scene, "pound peg knife");
  EXPECT_EQ(wrong.search.status, pddl::SearchStatus::kUnsolvable) << "a knife has no pound region";
}

TEST(TaskPlanning, UnsolvableGoalIsReportedAsSuch) {
  SymbolicScene scene;
  scene.objects = {knife(), spoon()};  // no container
  const PlanningResult r = solve(scene, "in knife spoon");
  EXPECT_EQ(r.search.status, pddl::SearchStatus::kUnsolvable);
  EXPECT_EQ(pddl::status_name(r.search.status), "unsolvable");
}

TEST(Association, MatchesByOverlapAndSizeOneToOne) {
  const std::vector<Box> objects{{10, 10, 109, 109}, {200, 50, 259, 149}, {400, 300, 420, 320}};
  const std::vector<ClassDetection> classes{
      {"bowl", {12, 8, 111, 106}, 0.9f},    // object 0
      {"knife", {198, 52, 262, 150}, 0.8f}, // object 1
      {"knife", {205, 60, 255, 140}, 0.7f}, // also overlaps object 1, less: left over
      {"cup", {400, 300, 500, 400}, 0.9f},  // overlaps object 2 but 25x its size
      {"mug", {10, 10, 109, 109}, 0.2f}};   // below min_score
  const Association a = associate(objects, classes);
  EXPECT_EQ(a.class_of_object, (std::vector<int>{0, 1, -1}));
  EXPECT_EQ(a.unmatched_objects, (std::vector<int>{2}));
  EXPECT_EQ(a.unmatched_classes, (std::vector<int>{2, 3, 4}));
  EXPECT_GT(a.iou[0], 0.9f);
  AssociationOptions loose;
  loose.min_iou = 0.02;
  loose.max_size_ratio = 30;
  EXPECT_EQ(associate(objects, classes, loose).class_of_object[2], 3);
  AssociationOptions bad;
  bad.min_iou = 0;
  EXPECT_THROW(associate(objects, classes, bad), std::invalid_argument);
}

TEST(Association, ReadsClassDetectionFilesAndNamesBadEntries) {
  const fs::path dir = fs::temp_directory_path() / ("affctx_assoc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "list.json") << R"([{"class": "Knife", "box": [1, 2, 30, 40], "score": 0.9}])";
  std::ofstream(dir / "infer.json") << R"({"format": "x", "detections": [{"class": "bowl", "box": [0, 0, 9, 9], "score": 1}]})";
  std::ofstream(dir / "bad.json") << R"([{"class": "bowl", "box": [0, 0, 9], "score": 1}])";
  const auto list = read_class_detections(dir / "list.json");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].category, "knife");
  EXPECT_EQ(list[0].box[3], 40.f);
  EXPECT_EQ(read_class_detections(dir / "infer.json").at(0).category, "bowl");
  try {
    read_class_detections(dir / "bad.json");
    FAIL() << "a three-number box";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: detection 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_class_detections(dir / "missing.json"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(StateKeeper, FileRoundTripAndErrors) {
  SymbolicScene scene;
  scene.objects = {spoon(), plate()};
  add_prop(scene, "beans", {0.5, 0.1, 0.02});
  Eigen::Isometry3d release = Eigen::Isometry3d::Identity();
  release.translation() = Eigen::Vector3d(0.6, 0, 0.12);
  const KeptState kept = keep_state(scene, {{"on", {"spoon", "plate"}}, {"has-grasp", {"spoon"}}},
                                    {{"spoon", {{0.6, 0, 0.02}, release}}});
  EXPECT_EQ(kept.relations.size(), 1u) << "affordance facts come from the objects, not the kept relations";
  const fs::path dir = fs::temp_directory_path() / ("affctx_kept_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  save_kept_state(dir / "state.json", kept);
  const KeptState back = load_kept_state(dir / "state.json");
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[0].name, "spoon");
  EXPECT_TRUE(back.objects[0].has(kScoop));
  ASSERT_TRUE(back.objects[0].kept_grasp.has_value());
  EXPECT_NEAR(back.objects[0].kept_grasp->translation().z(), 0.12, 1e-12);
  EXPECT_NEAR(back.objects[0].position->x(), 0.6, 1e-12);
  EXPECT_EQ(back.relations.at(0).text(), "(on spoon plate)");
  EXPECT_EQ(back.props.at(0).kind, "beans");
  std::ofstream(dir / "other.json") << R"({"format": "something-else"})";
  EXPECT_THROW(load_kept_state(dir / "other.json"), std::runtime_error);
  std::ofstream(dir / "broken.json") << R"({"format": "affctx-kept-state-1", "objects": [{"name": "x"}], "props": [], "relations": []})";
  try {
    load_kept_state(dir / "broken.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(StateKeeper, WhatIsSeenWins) {
  SymbolicScene before;
  before.objects = {spoon({0.5, -0.1, 0.01}, 0), plate({0.6, 0, 0.01}, 1)};
  const KeptState kept = keep_state(before, {{"on", {"spoon", "plate"}}}, {{"spoon", {{0.6, 0, 0.02}, std::nullopt}}});
  // Now the spoon is seen back on the table, 30 cm away, and has lost its scoop region to a noisy segmentation.
  SymbolicScene now;
  SceneObject seen_spoon = item("spoon", {kGrasp}, {0.3, -0.1, 0.01}, 0);
  now.objects = {seen_spoon, plate({0.6, 0, 0.01}, 1)};
  const MergeResult merged = merge_kept_state(now, kept);
  EXPECT_TRUE(merged.scene.relations.empty()) << "the kept (on spoon plate) is contradicted";
  EXPECT_FALSE(merged.scene.find("spoon")->has(kScoop));
  int seen_wins = 0;
  for (const auto& line : merged.report) seen_wins += line.rfind("seen wins", 0) == 0;
  EXPECT_EQ(seen_wins, 2) << "moved, and affordances";
  // An unclassed detection at the kept place is the kept object, and takes its name.
  SymbolicScene unnamed;
  SceneObject anonymous = item("object-1", {kGrasp, kScoop}, {0.601, 0.001, 0.02}, 0);
  anonymous.category.clear();
  unnamed.objects = {anonymous, plate({0.6, 0, 0.01}, 1)};
  const MergeResult named = merge_kept_state(unnamed, kept);
  ASSERT_NE(named.scene.find("spoon"), nullptr);
  EXPECT_EQ(named.scene.find("spoon")->detection, 0);
  EXPECT_EQ(named.scene.relations.size(), 1u) << "seen where it was kept: the relation holds";
}

}  // namespace
}  // namespace affctx::arm
