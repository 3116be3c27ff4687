#include <gtest/gtest.h>

#include <algorithm>

#include "pddl/pddl.h"
#include "pddl_test_domains.h"

namespace affctx::pddl {
namespace {

std::vector<std::string> action_texts(const GroundTask& t) {
  std::vector<std::string> out;
  for (const GroundAction& a : t.actions) out.push_back(a.text());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> fact_texts(const GroundTask& t) {
  std::vector<std::string> out;
  for (const Atom& a : t.facts) out.push_back(a.text());
  std::sort(out.begin(), out.end());
  return out;
}

GroundTask ground_texts(const std::string& domain, const std::string& problem) {
  const Domain d = parse_domain(domain);
  return ground(d, parse_problem(problem, d));
}

// Counted by hand: pick over 3 items, of which the static (graspable ?i) keeps 2; place-in over 3 x 2 and
// put-down over 3, of which the relaxation keeps those of the 2 graspable items.
TEST(PddlGround, TabletopCounts) {
  const GroundTask t = ground_texts(testing::kTabletopDomain, testing::tabletop_problem("(in knife bowl)"));
  EXPECT_EQ(t.schema_groundings, 3u + 6u + 3u);
  EXPECT_EQ(action_texts(t), (std::vector<std::string>{
                                 "(pick apple)", "(pick knife)", "(place-in apple bowl)", "(place-in apple mug)",
                                 "(place-in knife bowl)", "(place-in knife mug)", "(put-down apple)",
                                 "(put-down knife)"}));
  EXPECT_EQ(fact_texts(t), (std::vector<std::string>{
                               "(empty bowl)", "(empty mug)", "(hand-empty)", "(holding apple)", "(holding knife)",
                               "(in apple bowl)", "(in apple mug)", "(in knife bowl)", "(in knife mug)",
                               "(on-table apple)", "(on-table fork)", "(on-table knife)"}));
  EXPECT_EQ(t.init.size(), 6u);
  ASSERT_EQ(t.static_true.size(), 2u);
  EXPECT_EQ(t.static_true[0].text(), "(graspable apple)");
  ASSERT_EQ(t.goal.size(), 1u);
  ASSERT_EQ(t.goal[0].must_true.size(), 1u);
  EXPECT_EQ(t.facts[t.goal[0].must_true[0]].text(), "(in knife bowl)");
  EXPECT_TRUE(t.goal[0].must_false.empty());

  const auto pick = std::find_if(t.actions.begin(), t.actions.end(), [](const GroundAction& a) {
    return a.text() == "(pick knife)";
  });
  ASSERT_NE(pick, t.actions.end());
  EXPECT_EQ(pick->pre_true.size(), 2u);  // (graspable knife) is static: resolved, not a fact
  EXPECT_EQ(pick->add.size(), 1u);
  EXPECT_EQ(pick->del.size(), 2u);
  EXPECT_EQ(t.find(Atom{"holding", {"knife"}}), pick->add[0]);
  EXPECT_FALSE(t.find(Atom{"holding", {"fork"}}).has_value());
}

TEST(PddlGround, TypeHierarchyGivesSubtypeObjects) {
  // pick ?i - item ranges over the tools (a subtype) too, never over the containers.
  const GroundTask t = ground_texts(testing::kTabletopDomain, testing::tabletop_problem("(holding knife)"));
  for (const GroundAction& a : t.actions) {
    if (a.name != "pick") continue;
    EXPECT_TRUE(a.args[0] == "knife" || a.args[0] == "apple") << a.text();
  }
  EXPECT_TRUE(t.find(Atom{"holding", {"knife"}}).has_value());
}

// Equality and static facts decided while grounding; a negative precondition on a fluent kept for the search,
// and dropped where the atom can never be true.
TEST(PddlGround, EqualityStaticsAndNegativePreconditions) {
  const GroundTask t = ground_texts(testing::kRoomsDomain, testing::rooms_problem("(at r3)"));
  EXPECT_EQ(t.schema_groundings, 16u + 4u);
  EXPECT_EQ(action_texts(t), (std::vector<std::string>{"(move r1 r2)", "(move r2 r1)", "(move r2 r3)",
                                                       "(move r3 r2)", "(unlock r2)"}));
  EXPECT_EQ(fact_texts(t), (std::vector<std::string>{"(at r1)", "(at r2)", "(at r3)", "(locked r2)"}));
  EXPECT_EQ(t.static_true.size(), 8u);  // (has-key) and 7 (connected ...)
  for (const GroundAction& a : t.actions) {
    if (a.text() == "(move r1 r2)") {
      ASSERT_EQ(a.pre_false.size(), 1u);
      EXPECT_EQ(t.facts[a.pre_false[0]].text(), "(locked r2)");
    }
    if (a.text() == "(move r2 r1)") {
      EXPECT_TRUE(a.pre_false.empty());  // (locked r1) is never true
    }
  }
}

TEST(PddlGround, DisjunctivePreconditionGivesOneActionPerDisjunct) {
  const GroundTask t = ground_texts(R"(
(define (domain lights) (:requirements :strips :disjunctive-preconditions :existential-preconditions)
  (:constants a b c)
  (:predicates (on ?x) (switch ?x) (power) (battery ?x) (done))
  (:action finish :parameters ()
    :precondition (or (power) (exists (?b) (battery ?b)) (and (on a) (on b)))
    :effect (done))
  (:action turn-on :parameters (?x) :precondition (switch ?x) :effect (on ?x)))
)",
                                    R"(
(define (problem p) (:domain lights)
  (:init (switch a) (switch b) (battery c))
  (:goal (done)))
)");
  // (power) is static and false, (battery c) static and true: that disjunct makes finish unconditional, and
  // the weaker-precondition rule drops the (on a) (on b) disjunct it subsumes.
  std::vector<const GroundAction*> finish;
  for (const GroundAction& a : t.actions)
    if (a.name == "finish") finish.push_back(&a);
  ASSERT_EQ(finish.size(), 1u);
  EXPECT_TRUE(finish[0]->pre_true.empty());
}

TEST(PddlGround, DisjunctsOfFluentsStaySeparate) {
  const GroundTask t = ground_texts(R"(
(define (domain lights) (:requirements :strips :disjunctive-preconditions)
  (:constants a b c)
  (:predicates (on ?x) (switch ?x) (done))
  (:action finish :parameters () :precondition (or (on a) (and (on b) (not (on c)))) :effect (done))
  (:action turn-on :parameters (?x) :precondition (switch ?x) :effect (on ?x)))
)",
                                    R"(
(define (problem p) (:domain lights) (:init (switch a) (switch b) (switch c)) (:goal (done)))
)");
  size_t finish = 0;
  for (const GroundAction& a : t.actions) finish += a.name == "finish";
  EXPECT_EQ(finish, 2u);
}

TEST(PddlGround, GoalsInDisjunctiveNormalForm) {
  const Domain d = parse_domain(testing::kTabletopDomain);
  auto goal_of = [&](const std::string& g) { return ground(d, parse_problem(testing::tabletop_problem(g), d)).goal; };
  EXPECT_EQ(goal_of("(or (in knife bowl) (in apple mug))").size(), 2u);
  EXPECT_EQ(goal_of("(exists (?c - container) (in apple ?c))").size(), 2u);
  const auto all = goal_of("(forall (?c - container) (not (empty ?c)))");
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].must_false.size(), 2u);
  EXPECT_EQ(goal_of("(imply (graspable fork) (in fork bowl))").size(), 1u);  // static false premise: true
  EXPECT_TRUE(goal_of("(imply (graspable fork) (in fork bowl))")[0].must_true.empty());
  EXPECT_TRUE(goal_of("(in fork bowl)").empty());          // never reachable
  EXPECT_TRUE(goal_of("(= knife apple)").empty());         // false at grounding
  EXPECT_EQ(goal_of("(or (in knife bowl) (and (in knife bowl) (in apple mug)))").size(), 1u);  // subsumed
}

TEST(PddlGround, TooManyActionsIsAnError) {
  const Domain d = parse_domain(testing::kBlocksDomain);
  const Problem p = parse_problem(testing::kReverseTowerProblem, d);
  EXPECT_THROW(ground(d, p, 5), std::runtime_error);
  // stack and unstack include ?x = ?y: the domain does not exclude it, and the relaxation reaches (on a a).
  EXPECT_EQ(ground(d, p).actions.size(), 4u + 4u + 16u + 16u);
}

}  // namespace
}  // namespace affctx::pddl
