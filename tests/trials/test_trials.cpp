// The manipulation trials: each success check on hand-made cases (trials/trial_checks.h), the stage a trial fails at
// (trials/trials.h), determinism, the tables (trials/trial_report.h) and `affctx trials`.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "trials/trial_checks.h"
#include "trials/trial_report.h"
#include "trials/trials.h"
#include "datasets/umd_format.h"
#include "sim/tabletop.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;

const Eigen::Isometry3d kWorldFromBase(Eigen::Translation3d(-0.5, 0, 0));

// A hand-made object: one region of `affordance` on the surface of a box of `size` centred at `centre` (base
// frame), sampled every 3 mm; its model's bounding box is that box.
struct HandMade {
  sim::ToolModel model;
  TrueObject object;
};
HandMade box_object(int affordance, const Eigen::Vector3d& size, const Eigen::Vector3d& centre, const std::string& name) {
  HandMade h;
  h.model.aabb_min = -size / 2;
  h.model.aabb_max = size / 2;
  h.object.name = name + "_1";
  h.object.category = name;
  h.object.base_from_object = Eigen::Isometry3d(Eigen::Translation3d(centre));
  h.object.region_points.resize(8);
  auto& points = h.object.region_points[static_cast<size_t>(affordance)];
  // A grid of about 3 mm that reaches both ends of every side; the points on the box's faces.
  const Eigen::Vector3i n = (size / 0.003).array().ceil().cast<int>().max(1);
  for (int i = 0; i <= n.x(); ++i)
    for (int j = 0; j <= n.y(); ++j)
      for (int k = 0; k <= n.z(); ++k)
        if (i == 0 || i == n.x() || j == 0 || j == n.y() || k == 0 || k == n.z())
          points.push_back(size.cwiseProduct(Eigen::Vector3d(double(i) / n.x(), double(j) / n.y(), double(k) / n.z())) -
                           size / 2);
  return h;
}
// box_object's TrueObject points at its own model: fixes the pointer after the copy.
#define FIX(h) (h).object.model = &(h).model

// A hand-made prop: a box of `size` at `centre`, its task point at `target`.
HandMade prop_object(const Eigen::Vector3d& size, const Eigen::Vector3d& centre, const std::string& name,
                     const Eigen::Vector3d& target) {
  HandMade h = box_object(kGrasp, size, centre, name);
  h.object.region_points.assign(8, {});
  h.object.prop = true;
  h.object.prop_target = target;
  return h;
}

// A top-down grasp at p closing along `closing` (horizontal), TCP z down.
Eigen::Isometry3d top_down(const Eigen::Vector3d& p, const Eigen::Vector3d& closing) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = -Eigen::Vector3d::UnitZ(), y = closing.normalized(), x = y.cross(z);
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = p;
  return t;
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : points) m += p;
  return m / static_cast<double>(points.size());
}

TEST(TrialChecks, GraspAcrossAHandleHoldsAndGraspsBesideItDoNot) {
  // A handle 12 cm long (x), 2 cm wide, 2 cm high, lying on the table.
  HandMade handle = box_object(kGrasp, {0.12, 0.02, 0.02}, {0.5, 0, 0.01}, "handle");
  FIX(handle);
  const Eigen::Vector3d top(0.5, 0, 0.02);
  const Check ok = check_grasp(handle.object, kGrasp, top_down(top, Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(ok.ok) << ok.kind << ": " << ok.message;
  // Half a turn about the approach is the same grasp.
  EXPECT_TRUE(check_grasp(handle.object, kGrasp, top_down(top, -Eigen::Vector3d::UnitY())).ok);
  // Just beside the handle: the closing point 1.5 cm from its side.
  const Check beside = check_grasp(handle.object, kGrasp, top_down(top + Eigen::Vector3d(0, 0.025, 0), Eigen::Vector3d::UnitY()));
  EXPECT_FALSE(beside.ok);
  EXPECT_EQ(beside.kind, "grasp-off-region") << beside.message;
  // Past its end.
  const Check past = check_grasp(handle.object, kGrasp, top_down(top + Eigen::Vector3d(0.08, 0, 0), Eigen::Vector3d::UnitY()));
  EXPECT_EQ(past.kind, "grasp-off-region") << past.message;
  // The closing direction: 15 degrees off across holds, 25 does not.
  const auto turned = [&](double deg) {
    const double a = deg * 3.14159265358979 / 180;
    return top_down(top, Eigen::Vector3d(std::sin(a), std::cos(a), 0));
  };
  EXPECT_TRUE(check_grasp(handle.object, kGrasp, turned(15)).ok);
  const Check angle = check_grasp(handle.object, kGrasp, turned(25));
  EXPECT_EQ(angle.kind, "grasp-angle") << angle.message;
  // The fingers close on the handle's own affordance only: asked for wrap-grasp, the handle has none.
  EXPECT_FALSE(check_grasp(handle.object, kWrapGrasp, top_down(top, Eigen::Vector3d::UnitY())).ok);
  // A handle 10 cm wide does not fit between jaws that open 8 cm.
  HandMade wide = box_object(kGrasp, {0.3, 0.10, 0.02}, {0.5, 0, 0.01}, "slab");
  FIX(wide);
  const Check jaws = check_grasp(wide.object, kGrasp, top_down(top, Eigen::Vector3d::UnitY()));
  EXPECT_EQ(jaws.kind, "grasp-jaws") << jaws.message;
}

// A real knife from the generator: a grasp at its handle's middle holds; one just off the handle, onto the blade
// where it meets the handle, does not.
TEST(TrialChecks, KnifeGraspOnTheHandleHoldsOnTheBladeNot) {
  sim::TabletopSpec spec;
  spec.objects = {{"knife", sim::Vec3(0, 0, 0)}};  // along the world's x
  const sim::TabletopScene scene = sim::make_tabletop(spec, 11);
  const std::vector<TrueObject> objects = true_objects(scene, kWorldFromBase);
  const TrueObject& knife = objects.at(0);
  ASSERT_TRUE(knife.has(kGrasp));
  ASSERT_TRUE(knife.has(kCut));
  const std::vector<Eigen::Vector3d> handle = knife.region(kGrasp), blade = knife.region(kCut);
  // The handle's axis and top at its middle.
  const Eigen::Vector3d c = mean_of(handle);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : handle) cov += (p - c) * (p - c).transpose();
  Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  axis.z() = 0;
  axis.normalize();
  double top = 0;
  for (const auto& p : handle)
    if ((p - c).head<2>().norm() < 0.01) top = std::max(top, p.z());
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(axis);
  const Check on = check_grasp(knife, kGrasp, top_down({c.x(), c.y(), top}, across));
  EXPECT_TRUE(on.ok) << on.kind << ": " << on.message;
  // Onto the blade: 2 cm past the handle's end nearest the blade's centre.
  const Eigen::Vector3d towards = ((mean_of(blade) - c).dot(axis) > 0 ? 1.0 : -1.0) * axis;
  double end = 0;
  for (const auto& p : handle) end = std::max(end, (p - c).dot(towards));
  const Eigen::Vector3d on_blade = c + towards * (end + 0.02);
  double blade_top = 0;
  for (const auto& p : blade)
    if ((p - on_blade).head<2>().norm() < 0.01) blade_top = std::max(blade_top, p.z());
  const Check off = check_grasp(knife, kGrasp, top_down({on_blade.x(), on_blade.y(), blade_top}, across));
  EXPECT_EQ(off.kind, "grasp-off-region") << off.message;
}

TEST(TrialChecks, PlaceOverTheRegionAtTheRightHeight) {
  sim::TabletopSpec spec;
  spec.objects = {{"mug", sim::Vec3(0, -0.1, 0)}, {"turner", sim::Vec3(0, 0.12, 0)}};
  const sim::TabletopScene scene = sim::make_tabletop(spec, 5);
  const std::vector<TrueObject> objects = true_objects(scene, kWorldFromBase);
  const TrueObject& mug = objects.at(0);
  const TrueObject& turner = objects.at(1);
  // Over the mug's opening: its contain region's centre, the rim its highest point.
  const std::vector<Eigen::Vector3d> inside = mug.region(kContain);
  const Eigen::Vector3d c = mean_of(inside);
  double rim = 0;
  for (const auto& p : inside) rim = std::max(rim, p.z());
  const auto place = [&](const TrueObject& o, int affordance, const Eigen::Vector3d& bottom) {
    return check_place(o, affordance, bottom, bottom + Eigen::Vector3d(0, 0, 0.015));
  };
  const Check ok = place(mug, kContain, {c.x(), c.y(), rim + 0.02});
  EXPECT_TRUE(ok.ok) << ok.kind << ": " << ok.message;
  EXPECT_EQ(place(mug, kContain, {c.x(), c.y(), rim + 0.09}).kind, "place-too-high");
  EXPECT_EQ(place(mug, kContain, {c.x() + 0.08, c.y(), rim + 0.02}).kind, "place-off-region");
  // On the turner's blade: at its surface, not 2 cm into it.
  const std::vector<Eigen::Vector3d> blade = turner.region(kSupport);
  const Eigen::Vector3d s = mean_of(blade);
  double surface = 0;
  for (const auto& p : blade)
    if ((p - s).head<2>().norm() < 0.03) surface = std::max(surface, p.z());
  EXPECT_TRUE(place(turner, kSupport, {s.x(), s.y(), surface + 0.005}).ok);
  EXPECT_EQ(place(turner, kSupport, {s.x(), s.y(), surface - 0.02}).kind, "place-too-low");
  // The mug carries no support.
  EXPECT_EQ(place(mug, kSupport, {c.x(), c.y(), rim}).kind, "place-no-region");
}

TEST(TrialChecks, ToolUseHitsThePropOnlyWithItsRegion) {
  // Pound: a 3 cm head; the peg's top at (0.5, 0, 0.05).
  HandMade head = box_object(kPound, {0.03, 0.03, 0.03}, Eigen::Vector3d::Zero(), "hammer");
  FIX(head);
  HandMade peg = prop_object({0.08, 0.08, 0.05}, {0.5, 0, 0.025}, "peg", {0.5, 0, 0.05});
  FIX(peg);
  const auto at = [](const Eigen::Vector3d& p) { return Eigen::Isometry3d(Eigen::Translation3d(p)); };
  EXPECT_TRUE(check_tool_use(head.object, kPound, {at({0.5, 0, 0.12}), at({0.5, 0, 0.066})}, peg.object).ok);
  const Check high = check_tool_use(head.object, kPound, {at({0.5, 0, 0.12}), at({0.5, 0, 0.1})}, peg.object);
  EXPECT_EQ(high.kind, "pound-missed") << high.message;
  EXPECT_EQ(check_tool_use(head.object, kCut, {at({0.5, 0, 0.066})}, peg.object).kind, "cut-no-region");

  // Cut: a string 20 cm between posts along x at z = 0.09 (the prop's box 25 cm long); a blade edge 10 cm long.
  HandMade blade = box_object(kCut, {0.002, 0.10, 0.02}, Eigen::Vector3d::Zero(), "knife");
  FIX(blade);
  HandMade string = prop_object({0.27, 0.05, 0.1}, {0.5, 0, 0.05}, "string", {0.5, 0, 0.09});
  FIX(string);
  EXPECT_TRUE(check_tool_use(blade.object, kCut, {at({0.5, 0, 0.099})}, string.object).ok);
  EXPECT_EQ(check_tool_use(blade.object, kCut, {at({0.5, 0, 0.13})}, string.object).kind, "cut-missed");
  // Cut through the string beyond a post does not count.
  EXPECT_EQ(check_tool_use(blade.object, kCut, {at({0.66, 0, 0.099})}, string.object).kind, "cut-missed");

  // Scoop: into the heap's box, not beside it.
  HandMade bowl = box_object(kScoop, {0.04, 0.03, 0.01}, Eigen::Vector3d::Zero(), "spoon");
  FIX(bowl);
  HandMade beans = prop_object({0.06, 0.06, 0.03}, {0.5, 0.1, 0.015}, "beans", {0.5, 0.1, 0.03});
  FIX(beans);
  EXPECT_TRUE(check_tool_use(bowl.object, kScoop, {at({0.5, 0.1, 0.02})}, beans.object).ok);
  EXPECT_EQ(check_tool_use(bowl.object, kScoop, {at({0.5, 0.2, 0.02})}, beans.object).kind, "scoop-missed");
}

TEST(TrialChecks, CollisionsWithTheTableAndOtherObjects) {
  HandMade cup = box_object(kContain, {0.08, 0.08, 0.1}, {0.5, 0.1, 0.05}, "cup");
  FIX(cup);
  HandMade knife = box_object(kGrasp, {0.2, 0.02, 0.02}, {0.5, -0.1, 0.01}, "knife");
  FIX(knife);
  const std::vector<TrueObject> objects = {cup.object, knife.object};
  SweptSample s;
  s.base_from_tcp = top_down({0.5, -0.1, 0.02}, Eigen::Vector3d::UnitY());
  EXPECT_TRUE(check_collisions({s}, objects, {1}).ok) << "the knife is what the task touches";
  EXPECT_EQ(check_collisions({s}, objects, {}).kind, "collision-knife");
  SweptSample low = s;
  low.base_from_tcp.translation().z() = -0.02;
  EXPECT_EQ(check_collisions({s, low}, objects, {1}).kind, "collision-table");
  // The hand (20 cm wide) descending beside the cup reaches into it; 25 cm away it does not.
  SweptSample near = s;
  near.base_from_tcp = top_down({0.5, 0.02, 0.05}, Eigen::Vector3d::UnitY());
  EXPECT_EQ(check_collisions({near}, objects, {1}).kind, "collision-cup");
  near.base_from_tcp = top_down({0.5, -0.15, 0.05}, Eigen::Vector3d::UnitY());
  EXPECT_TRUE(check_collisions({near}, objects, {1}).ok);
  // A held knife swung into the cup.
  SweptSample held = s;
  held.held = 1;
  held.closed = true;
  held.base_from_tcp = top_down({0.5, -0.1, 0.3}, Eigen::Vector3d::UnitY());
  held.base_from_held = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.1, 0.05));
  const Check swung = check_collisions({held}, objects, {});
  EXPECT_EQ(swung.kind, "collision-cup") << swung.message;
}

// ---- trials ----------------------------------------------------------------------------------------------

TrialCase find_case(const std::string& scenario, const std::string& row, const std::string& similar = "") {
  for (const TrialCase& c : trial_cases(scenario))
    if (c.row == row && c.similar == similar) return c;
  throw std::logic_error("no case " + row);
}

TrialMethod truth_method() { return {"truth", {}, {}}; }

// A method that sees the truth with two affordances' labels swapped (on the map and in the counts).
TrialMethod swapped(const sim::TabletopScene& scene, int a, int b) {
  TrialMethod m;
  m.name = "swapped";
  m.predict = [&scene, a, b](const cv::Mat& bgr, const cv::Mat&) {
    sim::TabletopFrame frame = sim::render_tabletop(scene);
    train::Prediction p = truth_prediction(scene, frame);
    cv::Mat label = p.label.clone();
    label.setTo(a, p.label == b);
    label.setTo(b, p.label == a);
    p.label = label;
    for (auto& o : p.objects) std::swap(o.pixels[static_cast<size_t>(a - 1)], o.pixels[static_cast<size_t>(b - 1)]);
    (void)bgr;
    return p;
  };
  return m;
}

TEST(Trials, CasesCoverThePapersTables) {
  EXPECT_EQ(trial_cases("seen").size(), 12u);
  EXPECT_EQ(trial_cases("multiple").size(), 6u);
  EXPECT_EQ(trial_cases("unseen").size(), 9u);
  EXPECT_EQ(trial_cases("task").size(), 4u);
  EXPECT_EQ(trial_cases("pddl").size(), 4u);
  EXPECT_EQ(trial_cases("all").size(), 35u);
  EXPECT_THROW(trial_cases("kitchen"), std::invalid_argument);
  // Every row has its published counterpart.
  const auto paper = read_paper_manipulation(fs::path(AFFCTX_SOURCE_DIR) / "eval/data/paper_manipulation.csv");
  EXPECT_EQ(paper.size(), 35u);
  for (const TrialCase& c : trial_cases("all")) {
    const bool found = std::any_of(paper.begin(), paper.end(), [&](const PaperTrialRow& p) {
      return p.table == c.scenario && p.object == c.row && p.similar == c.similar;
    });
    EXPECT_TRUE(found) << c.id();
  }
  // A multiple scene: the target first, two objects without its affordance.
  const sim::TabletopScene scene = trial_scene(find_case("multiple", "knife"), 0, 1);
  ASSERT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.objects[0].category, "knife");
  for (size_t k = 1; k < 3; ++k) {
    const int category = datasets::category_index(scene.objects[k].category);
    ASSERT_GE(category, 0);
    EXPECT_EQ(datasets::category_attributes(category)[kGrasp - 1], 0) << scene.objects[k].category;
  }
}

TEST(Trials, StagesAreAttributedAsThePapersTables) {
  const TrialOptions options;
  const TrialCase knife = find_case("seen", "knife", "yes");
  const sim::TabletopScene scene = trial_scene(knife, 0, 3);
  const sim::TabletopFrame frame = sim::render_tabletop(scene);

  // The truth as the detector: every stage passes.
  const TrialResult done = run_trial(knife, 0, scene, frame, truth_method(), options);
  EXPECT_TRUE(done.perception && done.plan && done.act) << done.stage << " " << done.failure << ": " << done.message;
  EXPECT_EQ(done.stage, "");
  EXPECT_FALSE(done.picture.empty());
  EXPECT_EQ(done.log["format"], "affctx-trial-1");

  // A detector that finds nothing: Perception.
  TrialMethod blind{"blind", [](const cv::Mat& bgr, const cv::Mat&) {
                      train::Prediction p;
                      p.label = cv::Mat::zeros(bgr.size(), CV_8U);
                      return p;
                    }, {}};
  const TrialResult none = run_trial(knife, 0, scene, frame, blind, options);
  EXPECT_FALSE(none.perception || none.plan || none.act);
  EXPECT_EQ(none.stage, "perception");
  EXPECT_EQ(none.failure, "no-detection");

  // Handle and blade swapped: the grasp is found on the knife (Perception passes), but the planned grasp lies on
  // the blade: Plan.
  const TrialResult blade = run_trial(knife, 0, scene, frame, swapped(scene, kGrasp, kCut), options);
  EXPECT_TRUE(blade.perception);
  EXPECT_FALSE(blade.plan);
  EXPECT_EQ(blade.stage, "plan");
  EXPECT_EQ(blade.failure, "grasp-off-region") << blade.message;

  // The base 2 m away: perception and plan hold, IK cannot reach: Act.
  TrialOptions far = options;
  far.config.act.world_from_base = Eigen::Isometry3d(Eigen::Translation3d(-2.5, 0, 0));
  const TrialResult unreachable = run_trial(knife, 0, scene, frame, truth_method(), far);
  EXPECT_TRUE(unreachable.perception && unreachable.plan);
  EXPECT_FALSE(unreachable.act);
  EXPECT_EQ(unreachable.stage, "act");
  EXPECT_EQ(unreachable.failure, "ik") << unreachable.message;

  // In a multiple scene, a grasp found on a distractor: Perception (the wrong object).
  const TrialCase several = find_case("multiple", "knife");
  const sim::TabletopScene crowded = trial_scene(several, 0, 3);
  const sim::TabletopFrame crowded_frame = sim::render_tabletop(crowded);
  TrialMethod distracted{"distracted", [&](const cv::Mat&, const cv::Mat&) {
                           train::Prediction p = truth_prediction(crowded, crowded_frame);
                           // Only the distractor's detection, its pixels all "grasp".
                           const cv::Mat mask = crowded_frame.instance == crowded.objects[1].instance;
                           p.label = cv::Mat::zeros(crowded_frame.label.size(), CV_8U);
                           p.label.setTo(kGrasp, mask);
                           p.objects.erase(p.objects.begin());
                           p.objects.resize(1);
                           train::count_affordances(p.label, {}, p.objects[0]);
                           return p;
                         }, {}};
  const TrialResult wrong = run_trial(several, 0, crowded, crowded_frame, distracted, options);
  EXPECT_EQ(wrong.stage, "perception");
  EXPECT_EQ(wrong.failure, "wrong-object") << wrong.message;
}

TEST(Trials, CompoundTaskWithTheTruthAndWithoutClasses) {
  const TrialCase bowl = find_case("pddl", "pick knife or spoon into bowl");
  const sim::TabletopScene scene = trial_scene(bowl, 1, 2);
  const sim::TabletopFrame frame = sim::render_tabletop(scene);
  const TrialResult done = run_trial(bowl, 1, scene, frame, truth_method(), {});
  EXPECT_TRUE(done.act) << done.stage << " " << done.failure << ": " << done.message;
  ASSERT_TRUE(done.log.contains("phases"));
  EXPECT_FALSE(done.log["phases"][0]["plan"].empty());
  // An affordance detector without a class-aware one names nothing: the goal's objects are not found.
  TrialMethod unnamed{"unnamed", [&](const cv::Mat&, const cv::Mat&) { return truth_prediction(scene, frame); }, {}};
  const TrialResult none = run_trial(bowl, 1, scene, frame, unnamed, {});
  EXPECT_EQ(none.stage, "perception");
  EXPECT_EQ(none.failure, "not-named") << none.message;
}

// Execution noise fails Act, never the stages before it: the plan was right, the world or the hand moved.
TEST(Trials, ExecutionNoiseFailsAct) {
  const TrialCase hammer = find_case("task", "hammer");
  const TrialCase knife = find_case("seen", "knife", "yes");
  TrialOptions slip;
  slip.grasp_slip = 0.08;  // the hammer slides along the fingers by 8 cm (sd) when grasped
  TrialOptions jitter;
  jitter.pose_jitter = 0.05;  // objects move 5 cm (sd) between perception and execution
  jitter.yaw_jitter_deg = 20;
  int slipped = 0, moved = 0;
  for (int k = 0; k < 4; ++k) {
    const sim::TabletopScene a = trial_scene(hammer, k, 1);
    const sim::TabletopFrame fa = sim::render_tabletop(a);
    ASSERT_TRUE(run_trial(hammer, k, a, fa, truth_method(), {}).act) << "no noise, trial " << k;
    const TrialResult rs = run_trial(hammer, k, a, fa, truth_method(), slip);
    EXPECT_TRUE(rs.perception && rs.plan) << rs.message;
    slipped += !rs.act;
    const sim::TabletopScene b = trial_scene(knife, k, 1);
    const sim::TabletopFrame fb = sim::render_tabletop(b);
    const TrialResult rj = run_trial(knife, k, b, fb, truth_method(), jitter);
    EXPECT_TRUE(rj.perception && rj.plan) << rj.message;
    if (!rj.act) {
      ++moved;
      EXPECT_EQ(rj.stage, "act");
    }
  }
  EXPECT_GT(slipped, 0) << "an 8 cm slip along the handle should move the head off the peg";
  EXPECT_GT(moved, 0) << "5 cm of motion should take a handle from between the fingers";
}

TEST(Trials, DeterministicPerSeed) {
  const TrialCase cut = find_case("task", "knife");
  const sim::TabletopScene a = trial_scene(cut, 2, 7), b = trial_scene(cut, 2, 7);
  const sim::TabletopFrame fa = sim::render_tabletop(a), fb = sim::render_tabletop(b);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0);
  const TrialResult ra = run_trial(cut, 2, a, fa, truth_method(), {}), rb = run_trial(cut, 2, b, fb, truth_method(), {});
  nlohmann::json la = ra.log, lb = rb.log;
  la.erase("seconds");
  lb.erase("seconds");
  EXPECT_EQ(la, lb);
  // Another trial, another scene.
  const sim::TabletopFrame other = sim::render_tabletop(trial_scene(cut, 3, 7));
  EXPECT_GT(cv::norm(fa.bgr, other.bgr, cv::NORM_L1), 0);
}

TEST(TrialReport, TablesCountStagesBesideThePapersRows) {
  const auto paper = read_paper_manipulation(fs::path(AFFCTX_SOURCE_DIR) / "eval/data/paper_manipulation.csv");
  const TrialCase hammer = find_case("task", "hammer");
  std::vector<TrialResult> results;
  for (int k = 0; k < 10; ++k) {
    TrialResult r;
    r.c = hammer;
    r.method = "ours";
    r.trial = k;
    r.perception = k < 9;
    r.plan = k < 7;
    r.act = k < 6;
    r.stage = k < 6 ? "" : k < 7 ? "act" : k < 9 ? "plan" : "perception";
    r.failure = r.stage.empty() ? "" : "kind-" + r.stage;
    results.push_back(r);
  }
  const StageCounts n = count_stages(results, hammer.id(), "ours");
  EXPECT_EQ(n.trials, 10);
  EXPECT_EQ(n.perception, 9);
  EXPECT_EQ(n.plan, 7);
  EXPECT_EQ(n.act, 6);
  const std::string md = trial_tables(results, {"ours"}, paper, TableFormat::kMarkdown);
  EXPECT_NE(md.find("| hammer | grasp+pound | 10 | 8 | 8 | 9 | 7 | 6 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("Seen"), std::string::npos) << "only the scenarios that ran";
  const std::string tex = trial_tables(results, {"ours"}, paper, TableFormat::kLatex);
  EXPECT_NE(tex.find("hammer & grasp+pound & 10 & 8 & 8 & 9 & 7 & 6 \\\\"), std::string::npos) << tex;
  const std::string failures = failure_table(results, {"ours"});
  EXPECT_NE(failures.find("| ours | plan | kind-plan | 2 |"), std::string::npos) << failures;

  // A broken CSV names its file and line.
  const fs::path bad = fs::temp_directory_path() / "affctx_bad_manipulation.csv";
  std::ofstream(bad) << "# comment\nseen,knife,yes,grasp,AffContext,10,11,10\n";
  try {
    read_paper_manipulation(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("affctx_bad_manipulation.csv:2"), std::string::npos) << e.what();
  }
  fs::remove(bad);
}

}  // namespace
}  // namespace affctx::arm
