// Speed of the built-in planner on the shipped domain (planning/affordance.pddl), from the problem text to a
// validated plan (parse, ground, search, validate), as `affctx plan` runs it:
//   BM_PaperTask/k      the paper's four compound tasks (k = 1..4; tasks 3 and 4 in their second phase, with the
//                       kept relations), optimal (A*, h_max). Target: under 100 ms each.
//   BM_Generated/n/alg  generated tabletops of n objects (alternately a tool and a container, every other tool
//                       also pounds, a peg): every tool into its own container, the peg pounded. alg 0: A* h_max
//                       (optimal), 1: greedy h_FF. Target: greedy under 1 s at 12 objects.
// Counters: plan length, expanded states, ground actions.
#include <benchmark/benchmark.h>

#include "planning/symbolic_scene.h"
#include "planning/task_planning.h"

namespace affctx::arm {
namespace {

SceneObject object(const std::string& name, std::initializer_list<int> affordances, int detection) {
  SceneObject o;
  o.name = name;
  o.category = name.substr(0, name.find('-'));
  for (int id : affordances) o.affordances[id - 1] = true;
  o.detection = detection;
  return o;
}

using namespace datasets;

struct Case {
  SymbolicScene scene;
  std::string goal;
};

Case paper_task(int k) {
  Case c;
  auto& o = c.scene.objects;
  switch (k) {
    case 1:  // the knife into the bowl, the spoon a nuisance
      o = {object("knife", {kGrasp, kCut}, 0), object("spoon", {kGrasp, kScoop}, 1), object("bowl", {kContain}, 2)};
      c.goal = "in knife bowl";
      break;
    case 2:  // the trowel, not the spoon, scoops the beans
      o = {object("trowel", {kGrasp, kScoop}, 0), object("spoon", {kGrasp, kScoop}, 1)};
      add_prop(c.scene, "beans", {0.5, 0, 0});
      c.goal = "scoop beans trowel";
      break;
    case 3:  // second phase: the kept spoon from the plate into the bowl
      o = {object("plate", {kSupport}, 0), object("bowl", {kContain}, 1), object("spoon", {kGrasp, kScoop}, -1)};
      c.scene.relations = {{"on", {"spoon", "plate"}}};
      c.goal = "in spoon bowl";
      break;
    default:  // second phase: the spoon into whichever container the knife left empty
      o = {object("knife", {kGrasp, kCut}, -1), object("spoon", {kGrasp, kScoop}, 0), object("bowl", {kContain}, 1),
           object("cup", {kContain}, 2)};
      c.scene.relations = {{"in", {"knife", "cup"}}};
      c.goal = "in spoon ?c";
  }
  return c;
}

Case generated(int n) {
  Case c;
  int tools = 0, containers = 0;
  for (int i = 0; i < n; ++i) {
    if (i % 2 == 0) {
      ++tools;
      const bool pounds = tools % 2 == 0;
      c.scene.objects.push_back(object((pounds ? "hammer-" : "knife-") + std::to_string(tools),
                                       pounds ? std::initializer_list<int>{kGrasp, kPound}
                                              : std::initializer_list<int>{kGrasp, kCut},
                                       i));
    } else {
      c.scene.objects.push_back(object("bowl-" + std::to_string(++containers), {kContain, kWrapGrasp}, i));
    }
  }
  add_prop(c.scene, "peg", {0.5, 0, 0});
  std::vector<std::string> tool_names, container_names;
  for (const auto& o : c.scene.objects) (o.has(kContain) ? container_names : tool_names).push_back(o.name);
  for (size_t k = 0; k < container_names.size(); ++k)
    c.goal += (c.goal.empty() ? "" : ", ") + ("in " + tool_names[k] + " " + container_names[k]);
  if (n >= 4) c.goal += ", pound peg";
  return c;
}

void run(benchmark::State& state, const Case& c, pddl::Algorithm algorithm) {
  const std::string text = problem_pddl(c.scene, goal_to_pddl(c.goal, c.scene));
  PlannerOptions options;
  options.search.algorithm = algorithm;
  options.search.max_seconds = 20;
  PlanningResult r;
  for (auto _ : state) {
    const pddl::Problem problem = pddl::parse_problem(text, affordance_domain());
    r = plan_problem(affordance_domain(), problem, "", "", options);
    benchmark::DoNotOptimize(r);
  }
  if (r.search.status != pddl::SearchStatus::kSolved) {
    state.SkipWithError(("not solved: " + pddl::status_name(r.search.status) + " " + r.search.message).c_str());
    return;
  }
  state.counters["plan_length"] = static_cast<double>(r.search.plan.cost());
  state.counters["expanded"] = static_cast<double>(r.search.expanded);
  state.counters["ground_actions"] = static_cast<double>(r.ground_actions);
}

void BM_PaperTask(benchmark::State& state) {
  run(state, paper_task(static_cast<int>(state.range(0))), pddl::Algorithm::kAstarHmax);
}
BENCHMARK(BM_PaperTask)->DenseRange(1, 4)->Unit(benchmark::kMillisecond);

void BM_Generated(benchmark::State& state) {
  run(state, generated(static_cast<int>(state.range(0))),
      state.range(1) == 0 ? pddl::Algorithm::kAstarHmax : pddl::Algorithm::kGreedyHff);
}
BENCHMARK(BM_Generated)->ArgsProduct({{2, 4, 6, 8, 10, 12}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace affctx::arm

BENCHMARK_MAIN();
