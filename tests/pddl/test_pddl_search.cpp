#include <gtest/gtest.h>

#include "pddl/pddl.h"
#include "pddl_test_domains.h"

namespace affctx::pddl {
namespace {

const std::vector<Algorithm> kAll = {Algorithm::kAstarBlind, Algorithm::kAstarHmax, Algorithm::kGreedyHadd,
                                     Algorithm::kGreedyHff};

struct Solved {
  SearchResult result;
  Validation validation;
};

Solved plan_for(const std::string& domain_text, const std::string& problem_text, Algorithm algorithm) {
  const Domain d = parse_domain(domain_text);
  const Problem p = parse_problem(problem_text, d);
  SearchOptions options;
  options.algorithm = algorithm;
  Solved s{solve(ground(d, p), options), {}};
  s.validation = validate(d, p, s.result.plan);
  return s;
}

TEST(PddlSearch, AlgorithmNames) {
  EXPECT_EQ(parse_algorithm("astar"), Algorithm::kAstarHmax);
  EXPECT_EQ(parse_algorithm("astar-hmax"), Algorithm::kAstarHmax);
  EXPECT_EQ(parse_algorithm("astar-blind"), Algorithm::kAstarBlind);
  EXPECT_EQ(parse_algorithm("greedy"), Algorithm::kGreedyHff);
  EXPECT_EQ(parse_algorithm("greedy-ff"), Algorithm::kGreedyHff);
  EXPECT_EQ(parse_algorithm("greedy-add"), Algorithm::kGreedyHadd);
  EXPECT_THROW(parse_algorithm("dijkstra"), std::invalid_argument);
  for (Algorithm a : kAll) EXPECT_EQ(parse_algorithm(algorithm_name(a)), a);
  EXPECT_TRUE(is_optimal(Algorithm::kAstarBlind));
  EXPECT_FALSE(is_optimal(Algorithm::kGreedyHff));
  EXPECT_EQ(status_name(SearchStatus::kLimit), "search limit");
}

TEST(PddlSearch, OptimalBlocksworldLengths) {
  for (const auto& [problem, length] : std::vector<std::pair<std::string, size_t>>{
           {testing::kSussmanProblem, 6}, {testing::kReverseTowerProblem, 8}}) {
    for (Algorithm a : {Algorithm::kAstarBlind, Algorithm::kAstarHmax}) {
      const Solved s = plan_for(testing::kBlocksDomain, problem, a);
      ASSERT_EQ(s.result.status, SearchStatus::kSolved) << s.result.message;
      EXPECT_EQ(s.result.plan.cost(), length) << algorithm_name(a);
      EXPECT_TRUE(s.validation.valid) << s.validation.reason;
      EXPECT_EQ(s.result.planner, "builtin " + algorithm_name(a));
      EXPECT_GT(s.result.expanded, 0u);
      EXPECT_GE(s.result.generated, s.result.expanded);
    }
  }
  // h_max is informative: it expands fewer states than blind search on the same problem.
  const Solved blind = plan_for(testing::kBlocksDomain, testing::kReverseTowerProblem, Algorithm::kAstarBlind);
  const Solved hmax = plan_for(testing::kBlocksDomain, testing::kReverseTowerProblem, Algorithm::kAstarHmax);
  EXPECT_LT(hmax.result.expanded, blind.result.expanded);
}

// Gripper in the untyped IPC style (type predicates, upper case): with 4 balls and two hands the optimum is 11
// (two trips of pick, pick, move, drop, drop, and one move back between them).
TEST(PddlSearch, UntypedIpcStyleGripper) {
  const std::string domain = R"(
(define (domain GRIPPER)
  (:requirements :strips)
  (:predicates (ROOM ?r) (BALL ?b) (GRIPPER ?g) (AT-ROBBY ?r) (AT ?b ?r) (FREE ?g) (CARRY ?o ?g))
  (:action MOVE :parameters (?from ?to)
    :precondition (and (ROOM ?from) (ROOM ?to) (AT-ROBBY ?from))
    :effect (and (AT-ROBBY ?to) (not (AT-ROBBY ?from))))
  (:action PICK :parameters (?obj ?room ?gripper)
    :precondition (and (BALL ?obj) (ROOM ?room) (GRIPPER ?gripper) (AT ?obj ?room) (AT-ROBBY ?room) (FREE ?gripper))
    :effect (and (CARRY ?obj ?gripper) (not (AT ?obj ?room)) (not (FREE ?gripper))))
  (:action DROP :parameters (?obj ?room ?gripper)
    :precondition (and (BALL ?obj) (ROOM ?room) (GRIPPER ?gripper) (CARRY ?obj ?gripper) (AT-ROBBY ?room))
    :effect (and (AT ?obj ?room) (FREE ?gripper) (not (CARRY ?obj ?gripper)))))
)";
  const std::string problem = R"(
(define (problem STRIPS-GRIPPER-4) (:domain GRIPPER)
  (:objects ROOMA ROOMB BALL1 BALL2 BALL3 BALL4 LEFT RIGHT)
  (:init (ROOM ROOMA) (ROOM ROOMB) (BALL BALL1) (BALL BALL2) (BALL BALL3) (BALL BALL4) (GRIPPER LEFT) (GRIPPER RIGHT)
         (AT-ROBBY ROOMA) (FREE LEFT) (FREE RIGHT) (AT BALL1 ROOMA) (AT BALL2 ROOMA) (AT BALL3 ROOMA) (AT BALL4 ROOMA))
  (:goal (and (AT BALL1 ROOMB) (AT BALL2 ROOMB) (AT BALL3 ROOMB) (AT BALL4 ROOMB))))
)";
  const Domain d = parse_domain(domain);
  const GroundTask t = ground(d, parse_problem(problem, d));
  // The type predicates are static: move 2 x 2 (from = to allowed), pick and drop 4 balls x 2 rooms x 2 hands.
  EXPECT_EQ(t.actions.size(), 4u + 16u + 16u);
  for (Algorithm a : {Algorithm::kAstarHmax, Algorithm::kGreedyHff}) {
    const Solved s = plan_for(domain, problem, a);
    ASSERT_EQ(s.result.status, SearchStatus::kSolved) << s.result.message;
    if (is_optimal(a)) {
      EXPECT_EQ(s.result.plan.cost(), 11u);
    }
    EXPECT_TRUE(s.validation.valid) << s.validation.reason;
  }
}

TEST(PddlSearch, GreedyFindsValidPlans) {
  for (Algorithm a : {Algorithm::kGreedyHadd, Algorithm::kGreedyHff}) {
    for (const std::string& problem : {testing::kSussmanProblem, testing::kReverseTowerProblem}) {
      const Solved s = plan_for(testing::kBlocksDomain, problem, a);
      ASSERT_EQ(s.result.status, SearchStatus::kSolved) << s.result.message;
      EXPECT_TRUE(s.validation.valid) << s.validation.reason;
    }
    const Solved t = plan_for(testing::kTabletopDomain,
                              testing::tabletop_problem("(and (in knife bowl) (in apple mug))"), a);
    ASSERT_EQ(t.result.status, SearchStatus::kSolved) << t.result.message;
    EXPECT_TRUE(t.validation.valid) << t.validation.reason;
    EXPECT_EQ(t.result.plan.cost(), 4u);
  }
}

TEST(PddlSearch, NegativePreconditionIsEnforced) {
  // Without (not (locked ?to)) the robot would walk r1 -> r2 -> r3 in 2 steps; it must unlock r2 first.
  for (Algorithm a : kAll) {
    const Solved s = plan_for(testing::kRoomsDomain, testing::rooms_problem("(at r3)"), a);
    ASSERT_EQ(s.result.status, SearchStatus::kSolved) << s.result.message;
    ASSERT_EQ(s.result.plan.cost(), 3u) << algorithm_name(a);
    EXPECT_EQ(s.result.plan.steps[0].text(), "(unlock r2)");
    EXPECT_TRUE(s.validation.valid) << s.validation.reason;
  }
}

TEST(PddlSearch, NegativeGoal) {
  const Solved s = plan_for(testing::kRoomsDomain, testing::rooms_problem("(and (not (at r1)) (not (locked r2)))"),
                            Algorithm::kAstarHmax);
  ASSERT_EQ(s.result.status, SearchStatus::kSolved) << s.result.message;
  EXPECT_EQ(s.result.plan.cost(), 2u);  // unlock r2, move r1 r2
  EXPECT_TRUE(s.validation.valid) << s.validation.reason;
}

TEST(PddlSearch, DisjunctiveExistentialAndUniversalGoals) {
  const std::vector<std::pair<std::string, size_t>> goals = {
      {"(or (in knife bowl) (in apple mug))", 2},
      {"(exists (?c - container) (in apple ?c))", 2},
      {"(forall (?c - container) (not (empty ?c)))", 4},
      {"(and (hand-empty) (exists (?i - item) (and (in ?i mug) (not (= ?i apple)))))", 2},
  };
  for (const auto& [goal, length] : goals) {
    for (Algorithm a : kAll) {
      const Solved s = plan_for(testing::kTabletopDomain, testing::tabletop_problem(goal), a);
      ASSERT_EQ(s.result.status, SearchStatus::kSolved) << goal << ": " << s.result.message;
      if (is_optimal(a)) {
        EXPECT_EQ(s.result.plan.cost(), length) << goal;
      }
      EXPECT_TRUE(s.validation.valid) << goal << ": " << s.validation.reason;
    }
  }
}

TEST(PddlSearch, GoalTrueInitiallyNeedsNoSteps) {
  const Solved s = plan_for(testing::kTabletopDomain, testing::tabletop_problem("(on-table fork)"),
                            Algorithm::kGreedyHff);
  ASSERT_EQ(s.result.status, SearchStatus::kSolved);
  EXPECT_EQ(s.result.plan.cost(), 0u);
}

TEST(PddlSearch, RelaxedUnreachableGoalIsUnsolvable) {
  for (Algorithm a : kAll) {
    // r4 is connected to nothing: even the relaxation never reaches it.
    const Solved s = plan_for(testing::kRoomsDomain, testing::rooms_problem("(at r4)"), a);
    EXPECT_EQ(s.result.status, SearchStatus::kUnsolvable);
    EXPECT_FALSE(s.result.message.empty());
    EXPECT_EQ(s.result.expanded, 0u);
    // Grounds to false: (connected r1 r3) is static and false.
    const Solved f = plan_for(testing::kRoomsDomain, testing::rooms_problem("(connected r1 r3)"), a);
    EXPECT_EQ(f.result.status, SearchStatus::kUnsolvable);
    EXPECT_NE(f.result.message.find("grounds to false"), std::string::npos) << f.result.message;
  }
}

TEST(PddlSearch, ExhaustedStateSpaceIsUnsolvable) {
  // Being in two rooms at once is reachable in the delete relaxation (at r1 is never deleted there), but not
  // in any real state: only searching the whole reachable space proves it.
  for (Algorithm a : kAll) {
    const Solved s = plan_for(testing::kRoomsDomain, testing::rooms_problem("(and (at r1) (at r3))"), a);
    EXPECT_EQ(s.result.status, SearchStatus::kUnsolvable) << algorithm_name(a);
    EXPECT_NE(s.result.message.find("reachable states were searched"), std::string::npos) << s.result.message;
    EXPECT_GT(s.result.expanded, 0u);
  }
}

TEST(PddlSearch, LimitsAreNotProofs) {
  const Domain d = parse_domain(testing::kBlocksDomain);
  const GroundTask t = ground(d, parse_problem(testing::kReverseTowerProblem, d));
  SearchOptions options;
  options.algorithm = Algorithm::kAstarBlind;
  options.max_expansions = 3;
  const SearchResult r = solve(t, options);
  EXPECT_EQ(r.status, SearchStatus::kLimit);
  EXPECT_EQ(r.expanded, 3u);
  EXPECT_NE(r.message.find("max_expansions"), std::string::npos);
}

}  // namespace
}  // namespace affctx::pddl
