// Plan files in the IPC format other planners write ("(pick knife)" per line, ';' comments): read from a file and
// validated against two problems (blocksworld's Sussman anomaly and a typed table-top problem).
#include "pddl/pddl.h"
#include "tests/fuzz/fuzz_input.h"
#include "tests/pddl/pddl_test_domains.h"

AFFCTX_FUZZ_TARGET(plan) {
  using namespace affctx;
  namespace t = pddl::testing;
  static const pddl::Domain blocks = pddl::parse_domain(t::kBlocksDomain, "blocks");
  static const pddl::Problem sussman = pddl::parse_problem(t::kSussmanProblem, blocks, "sussman");
  static const pddl::Domain tabletop = pddl::parse_domain(t::kTabletopDomain, "tabletop");
  static const pddl::Problem tidy = pddl::parse_problem(t::tabletop_problem("(in knife bowl)"), tabletop, "tidy");
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz.plan");
  fuzz::expect_contract_on_file("read_plan + validate", file, [&] {
    const pddl::Plan plan = pddl::read_plan(file);
    pddl::validate(blocks, sussman, plan);
    pddl::validate(tabletop, tidy, plan);
  });
}
