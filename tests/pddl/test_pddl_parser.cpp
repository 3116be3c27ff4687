#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pddl/pddl.h"
#include "pddl_test_domains.h"

namespace affctx::pddl {
namespace {

using testing::kTabletopDomain;

// The error a text raises, for asserting on its place and message.
ParseError domain_error(const std::string& text) {
  try {
    parse_domain(text, "d.pddl");
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError for:\n" << text;
  return ParseError("", 0, 0, "");
}

ParseError problem_error(const std::string& text, const Domain& domain) {
  try {
    parse_problem(text, domain, "p.pddl");
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError for:\n" << text;
  return ParseError("", 0, 0, "");
}

TEST(PddlParser, ReadsTheTabletopDomain) {
  const Domain d = parse_domain(kTabletopDomain);
  EXPECT_EQ(d.name, "tabletop");
  EXPECT_EQ(d.requirements.size(), 7u);
  ASSERT_EQ(d.types.size(), 5u);
  EXPECT_EQ(d.types[0].name, "item");
  EXPECT_EQ(d.types[0].type, "object");
  EXPECT_EQ(d.types[2].name, "tool");
  EXPECT_EQ(d.types[2].type, "item");
  ASSERT_EQ(d.predicates.size(), 6u);
  EXPECT_EQ(d.predicates[1].name, "in");
  ASSERT_EQ(d.predicates[1].parameters.size(), 2u);
  EXPECT_EQ(d.predicates[1].parameters[1].name, "?c");
  EXPECT_EQ(d.predicates[1].parameters[1].type, "container");
  ASSERT_EQ(d.actions.size(), 3u);
  const ActionSchema& pick = d.actions[0];
  EXPECT_EQ(pick.name, "pick");
  ASSERT_EQ(pick.parameters.size(), 1u);
  EXPECT_EQ(pick.parameters[0].type, "item");
  EXPECT_EQ(pick.precondition.kind, Formula::Kind::kAnd);
  EXPECT_EQ(pick.precondition.children.size(), 3u);
  ASSERT_EQ(pick.effect.size(), 3u);
  EXPECT_TRUE(pick.effect[0].positive);
  EXPECT_FALSE(pick.effect[1].positive);
  EXPECT_EQ(pick.effect[1].atom.text(), "(hand-empty)");

  const Problem p = parse_problem(testing::tabletop_problem("(in knife bowl)"), d);
  EXPECT_EQ(p.name, "tidy");
  EXPECT_EQ(p.domain_name, "tabletop");
  ASSERT_EQ(p.objects.size(), 5u);
  EXPECT_EQ(p.objects[1].name, "fork");
  EXPECT_EQ(p.objects[1].type, "tool");
  EXPECT_EQ(p.init.size(), 8u);
  EXPECT_EQ(p.goal.kind, Formula::Kind::kAtom);
  EXPECT_EQ(p.goal.atom.text(), "(in knife bowl)");
}

TEST(PddlParser, NamesAreCaseInsensitive) {
  const Domain d = parse_domain(R"((DEFINE (DOMAIN Mixed) (:Requirements :STRIPS)
    (:PREDICATES (Lit ?X))
    (:ACTION Switch-On :Parameters (?X) :Precondition (NOT (Lit ?X)) :Effect (LIT ?x))))");
  EXPECT_EQ(d.name, "mixed");
  EXPECT_EQ(d.actions[0].name, "switch-on");
  EXPECT_EQ(d.actions[0].parameters[0].name, "?x");
  EXPECT_EQ(d.actions[0].effect[0].atom.text(), "(lit ?x)");
  const Problem p = parse_problem("(define (problem P1) (:domain MIXED) (:objects Lamp) (:init) (:goal (lit LAMP)))", d);
  EXPECT_EQ(p.goal.atom.text(), "(lit lamp)");
}

TEST(PddlParser, FormulasOfTheSubset) {
  const Domain d = parse_domain(R"(
(define (domain f) (:requirements :adl)
  (:constants home)
  (:predicates (p ?x) (q ?x ?y))
  (:action a :parameters (?x ?y)
    :precondition (and (imply (p ?x) (q ?x ?y)) (or (= ?x home) (not (= ?x ?y)))
                       (exists (?z) (q ?z ?x)) (forall (?z) (not (q ?x ?z))))
    :effect (and)))
)");
  const Formula& pre = d.actions[0].precondition;
  ASSERT_EQ(pre.children.size(), 4u);
  EXPECT_EQ(pre.children[0].kind, Formula::Kind::kImply);
  EXPECT_EQ(pre.children[1].kind, Formula::Kind::kOr);
  EXPECT_EQ(pre.children[1].children[0].kind, Formula::Kind::kEquals);
  EXPECT_EQ(pre.children[1].children[0].atom.args, (std::vector<std::string>{"?x", "home"}));
  EXPECT_EQ(pre.children[2].kind, Formula::Kind::kExists);
  EXPECT_EQ(pre.children[2].variables[0].name, "?z");
  EXPECT_EQ(pre.children[3].kind, Formula::Kind::kForall);
  EXPECT_TRUE(d.actions[0].effect.empty());
}

TEST(PddlParser, TypeHierarchyWithImplicitParents) {
  // `vehicle` is only named as a parent; it is declared under object, and may be given its own parent later.
  const Domain d = parse_domain(R"((define (domain t) (:requirements :typing)
    (:types truck van - vehicle vehicle - thing thing)
    (:predicates (at ?v - vehicle)) ))");
  ASSERT_EQ(d.types.size(), 4u);
  EXPECT_EQ(d.types[0].name, "vehicle");
  EXPECT_EQ(d.types[0].type, "thing");
  EXPECT_EQ(d.types[1].name, "truck");
  EXPECT_EQ(d.types[1].type, "vehicle");
  EXPECT_EQ(d.types[3].name, "thing");
  EXPECT_EQ(d.types[3].type, "object");

  const ParseError cycle = domain_error("(define (domain t) (:types a - b b - a))");
  EXPECT_NE(std::string(cycle.what()).find("cycle"), std::string::npos) << cycle.what();
  const ParseError two = domain_error("(define (domain t) (:types a - b a - c))");
  EXPECT_NE(std::string(two.what()).find("two parents"), std::string::npos) << two.what();
}

TEST(PddlParser, UnbalancedParenthesesNameTheOpenOne) {
  const ParseError e = domain_error("(define (domain d)\n  (:predicates (p)\n");
  EXPECT_EQ(e.source, "d.pddl");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 3);
  EXPECT_NE(std::string(e.what()).find("d.pddl:2:3: unbalanced '('"), std::string::npos) << e.what();

  const ParseError extra = domain_error("(define (domain d))\n   )");
  EXPECT_EQ(extra.line, 2);
  EXPECT_EQ(extra.column, 4);
  EXPECT_NE(std::string(extra.what()).find("unbalanced ')'"), std::string::npos) << extra.what();
}

TEST(PddlParser, ConditionalEffectIsOutsideTheSubset) {
  const ParseError e = domain_error(R"((define (domain d) (:predicates (p) (q))
  (:action a :parameters ()
    :effect (and (p)
                 (when (p) (q))))))");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.column, 19);
  EXPECT_NE(std::string(e.what()).find("conditional effects ('when')"), std::string::npos) << e.what();
}

TEST(PddlParser, UndeclaredPredicate) {
  const ParseError e = domain_error(R"((define (domain d) (:predicates (p ?x))
  (:action a :parameters (?x) :precondition (and (p ?x) (holding ?x)) :effect (p ?x))))");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 58);
  EXPECT_NE(std::string(e.what()).find("undeclared predicate 'holding'"), std::string::npos) << e.what();
}

TEST(PddlParser, WrongArity) {
  const ParseError e = domain_error(R"((define (domain d) (:predicates (on ?x ?y))
  (:action a :parameters (?x) :precondition (on ?x) :effect (and))))");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 45);
  EXPECT_NE(std::string(e.what()).find("'on' takes 2 argument(s), got 1"), std::string::npos) << e.what();
}

TEST(PddlParser, UnknownType) {
  const ParseError e = domain_error(R"((define (domain d) (:requirements :typing) (:types block)
  (:predicates (clear ?x - blok))))");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 28);
  EXPECT_NE(std::string(e.what()).find("unknown type 'blok'"), std::string::npos) << e.what();
}

TEST(PddlParser, EitherTypes) {
  const ParseError e = domain_error(R"((define (domain d) (:requirements :typing) (:types a b)
  (:predicates (p ?x - (either a b)))))");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 24);
  EXPECT_NE(std::string(e.what()).find("'either' types"), std::string::npos) << e.what();
}

TEST(PddlParser, OtherConstructsOutsideTheSubset) {
  struct Case {
    std::string text, message;
    int line, column;
  };
  const std::vector<Case> cases = {
      {"(define (domain d)\n (:functions (total-cost)))", "numeric fluents (:functions)", 2, 2},
      {"(define (domain d)\n (:durative-action a))", "durative actions", 2, 2},
      {"(define (domain d) (:predicates (p))\n (:derived (p) (p)))", "derived predicates", 2, 2},
      {"(define (domain d) (:requirements :strips\n :conditional-effects))", "requirement :conditional-effects", 2, 2},
      {"(define (domain d) (:predicates (p))\n (:action a :effect (increase (p) 1)))", "numeric effects ('increase')", 2,
       22},
      {"(define (domain d) (:predicates (p ?x))\n (:action a :effect (forall (?x) (p ?x))))", "universal effects", 2,
       22},
      {"(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?y)))",
       "undeclared variable '?y'", 2, 47},
      {"(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p home)))",
       "unknown object or constant 'home'", 2, 47},
  };
  for (const Case& c : cases) {
    const ParseError e = domain_error(c.text);
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    EXPECT_EQ(e.line, c.line) << e.what();
    EXPECT_EQ(e.column, c.column) << e.what();
  }
}

TEST(PddlParser, ProblemErrors) {
  const Domain d = parse_domain(kTabletopDomain);
  const ParseError other = problem_error("(define (problem p)\n  (:domain kitchen) (:init) (:goal (and)))", d);
  EXPECT_EQ(other.line, 2);
  EXPECT_EQ(other.column, 12);
  EXPECT_NE(std::string(other.what()).find("for domain 'kitchen', not 'tabletop'"), std::string::npos);

  const ParseError object = problem_error(
      "(define (problem p) (:domain tabletop) (:objects knife - tool)\n (:init (on-table spoon)) (:goal (and)))", d);
  EXPECT_EQ(object.line, 2);
  EXPECT_EQ(object.column, 19);
  EXPECT_NE(std::string(object.what()).find("unknown object or constant 'spoon'"), std::string::npos);

  const ParseError type =
      problem_error("(define (problem p) (:domain tabletop) (:objects knife - spoon) (:init) (:goal (and)))", d);
  EXPECT_NE(std::string(type.what()).find("unknown type 'spoon'"), std::string::npos);

  const ParseError arity = problem_error(
      "(define (problem p) (:domain tabletop) (:objects knife - tool) (:init) (:goal (holding knife knife)))", d);
  EXPECT_NE(std::string(arity.what()).find("'holding' takes 1 argument(s), got 2"), std::string::npos);

  const ParseError metric = problem_error(
      "(define (problem p) (:domain tabletop) (:init) (:goal (and)) (:metric minimize (total-cost)))", d);
  EXPECT_NE(std::string(metric.what()).find(":metric"), std::string::npos);

  const ParseError no_goal = problem_error("(define (problem p) (:domain tabletop) (:init))", d);
  EXPECT_NE(std::string(no_goal.what()).find("no (:goal"), std::string::npos);
}

TEST(PddlParser, FilesNameThemselvesInErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("affctx_pddl_parser_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "broken.pddl";
  std::ofstream(path) << "(define (domain d)\n  (:predicates (p ?x - thing)))\n";
  try {
    read_domain(path);
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.source, path.string());
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":2:", 0), 0u) << e.what();
  }
  EXPECT_THROW(read_domain(dir / "missing.pddl"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace affctx::pddl
