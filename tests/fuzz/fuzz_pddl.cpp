// PDDL domains and problems: the text as a domain (parsed, then grounded with an empty problem of its own), and
// as a problem of the shipped affordance domain (parsed, grounded, and searched a little). Errors name the source
// and the line.
#include "pddl/pddl.h"
#include "planning/affordance_domain_text.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(pddl) {
  using namespace affctx;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_contract("parse_domain + ground", "fuzz_domain.pddl", [&] {
    const pddl::Domain domain = pddl::parse_domain(text, "fuzz_domain.pddl");
    const pddl::Problem problem = pddl::parse_problem(
        "(define (problem empty) (:domain " + domain.name + ") (:init) (:goal (and)))", domain, "fuzz_domain.pddl");
    pddl::ground(domain, problem, 100'000);
  });
  static const pddl::Domain affordance = pddl::parse_domain(kAffordanceDomainText, "affordance.pddl");
  fuzz::expect_contract("parse_problem + ground + solve", "fuzz_problem.pddl", [&] {
    const pddl::Problem problem = pddl::parse_problem(text, affordance, "fuzz_problem.pddl");
    const pddl::GroundTask task = pddl::ground(affordance, problem, 100'000);
    pddl::SearchOptions options;
    options.max_expansions = 2'000;
    options.max_seconds = 2;
    pddl::solve(task, options);
  });
}
