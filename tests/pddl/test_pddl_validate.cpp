#include <gtest/gtest.h>

#include "pddl/pddl.h"
#include "pddl_test_domains.h"

namespace affctx::pddl {
namespace {

Plan plan_of(const std::vector<std::vector<std::string>>& steps) {
  Plan plan;
  for (const auto& s : steps) plan.steps.push_back(PlanStep{s[0], {s.begin() + 1, s.end()}});
  return plan;
}

class PddlValidate : public ::testing::Test {
 protected:
  Domain domain = parse_domain(testing::kTabletopDomain);
  Problem problem = parse_problem(testing::tabletop_problem("(and (in knife bowl) (in apple mug))"), domain);
};

TEST_F(PddlValidate, AcceptsTheSolversPlans) {
  const GroundTask task = ground(domain, problem);
  for (Algorithm a : {Algorithm::kAstarBlind, Algorithm::kAstarHmax, Algorithm::kGreedyHadd, Algorithm::kGreedyHff}) {
    SearchOptions options;
    options.algorithm = a;
    const SearchResult r = solve(task, options);
    ASSERT_EQ(r.status, SearchStatus::kSolved);
    const Validation v = validate(domain, problem, r.plan);
    EXPECT_TRUE(v.valid) << v.reason;
    EXPECT_EQ(v.failed_step, -1);
    EXPECT_EQ(v.reason, "");
  }
}

TEST_F(PddlValidate, FinalStateHasEveryTrueAtomSorted) {
  const Validation v = validate(domain, problem,
                                plan_of({{"pick", "knife"}, {"place-in", "knife", "bowl"}, {"pick", "apple"},
                                         {"place-in", "apple", "mug"}}));
  ASSERT_TRUE(v.valid) << v.reason;
  std::vector<std::string> texts;
  for (const Atom& a : v.final_state) texts.push_back(a.text());
  EXPECT_EQ(texts, (std::vector<std::string>{"(graspable apple)", "(graspable knife)", "(hand-empty)",
                                             "(in apple mug)", "(in knife bowl)", "(on-table fork)"}));
}

TEST_F(PddlValidate, WrongOrderFailsAtTheStep) {
  const Validation v = validate(domain, problem,
                                plan_of({{"pick", "knife"}, {"place-in", "knife", "bowl"}, {"place-in", "apple", "mug"},
                                         {"pick", "apple"}}));
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.failed_step, 2);
  EXPECT_EQ(v.reason, "step 2 (place-in apple mug): precondition (holding apple) is false");
  // The state after the last applicable step.
  EXPECT_NE(std::find(v.final_state.begin(), v.final_state.end(), Atom{"in", {"knife", "bowl"}}), v.final_state.end());

  const Validation full = validate(domain, problem,
                                   plan_of({{"pick", "knife"}, {"place-in", "knife", "bowl"}, {"pick", "apple"},
                                            {"place-in", "apple", "bowl"}}));
  EXPECT_EQ(full.failed_step, 3);
  EXPECT_EQ(full.reason, "step 3 (place-in apple bowl): precondition (empty bowl) is false");
}

TEST_F(PddlValidate, BadStepsNameTheirReason) {
  const Validation unknown = validate(domain, problem, plan_of({{"pick", "knife"}, {"throw", "knife"}}));
  EXPECT_EQ(unknown.failed_step, 1);
  EXPECT_EQ(unknown.reason, "step 1 (throw knife): unknown action 'throw'");

  const Validation type = validate(domain, problem, plan_of({{"pick", "bowl"}}));
  EXPECT_EQ(type.failed_step, 0);
  EXPECT_EQ(type.reason, "step 0 (pick bowl): 'bowl' is of type bowl, not item (parameter ?i)");

  const Validation arity = validate(domain, problem, plan_of({{"place-in", "knife"}}));
  EXPECT_EQ(arity.failed_step, 0);
  EXPECT_EQ(arity.reason, "step 0 (place-in knife): 'place-in' takes 2 argument(s), got 1");

  const Validation object = validate(domain, problem, plan_of({{"pick", "spoon"}}));
  EXPECT_EQ(object.reason, "step 0 (pick spoon): unknown object 'spoon'");

  const Validation statics = validate(domain, problem, plan_of({{"pick", "fork"}}));
  EXPECT_EQ(statics.reason, "step 0 (pick fork): precondition (graspable fork) is false");
}

TEST_F(PddlValidate, GoalNotReached) {
  const Validation v = validate(domain, problem, plan_of({{"pick", "knife"}, {"place-in", "knife", "bowl"}}));
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.failed_step, -1);
  EXPECT_EQ(v.reason, "goal not reached: (in apple mug) is false");
}

TEST_F(PddlValidate, QuantifiedPreconditionsAndAddAfterDelete) {
  const Domain d = parse_domain(R"(
(define (domain q) (:requirements :typing :universal-preconditions :negative-preconditions)
  (:types box)
  (:predicates (open ?b - box) (seen ?b - box) (done))
  (:action finish :parameters () :precondition (forall (?b - box) (open ?b)) :effect (done))
  (:action open :parameters (?b - box) :precondition (not (open ?b)) :effect (open ?b))
  (:action look :parameters (?b - box) :precondition (open ?b) :effect (and (not (seen ?b)) (seen ?b))))
)");
  const Problem p = parse_problem("(define (problem p) (:domain q) (:objects x y - box) (:init) (:goal (done)))", d);
  const Validation early = validate(d, p, plan_of({{"open", "x"}, {"finish"}}));
  EXPECT_EQ(early.reason, "step 1 (finish): precondition (open y) is false");
  const Validation v = validate(d, p, plan_of({{"open", "x"}, {"open", "y"}, {"look", "x"}, {"finish"}}));
  EXPECT_TRUE(v.valid) << v.reason;
  // look deletes and adds (seen x): the add wins.
  EXPECT_NE(std::find(v.final_state.begin(), v.final_state.end(), Atom{"seen", {"x"}}), v.final_state.end());
  // The grounded search agrees with the validator.
  const SearchResult r = solve(ground(d, p));
  ASSERT_EQ(r.status, SearchStatus::kSolved);
  EXPECT_EQ(r.plan.cost(), 3u);
  EXPECT_TRUE(validate(d, p, r.plan).valid);
}

}  // namespace
}  // namespace affctx::pddl
