#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "pddl/pddl.h"

namespace affctx::pddl {
namespace {

TEST(PddlPlanIo, IpcRoundTrip) {
  Plan plan;
  plan.steps = {PlanStep{"pick", {"knife"}}, PlanStep{"place-in", {"knife", "bowl"}}, PlanStep{"wait", {}}};
  const std::string text = to_ipc(plan);
  EXPECT_EQ(text, "(pick knife)\n(place-in knife bowl)\n(wait)\n; cost = 3 (unit cost)\n");
  const Plan back = parse_ipc(text);
  ASSERT_EQ(back.steps.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.steps[k].action, plan.steps[k].action);
    EXPECT_EQ(back.steps[k].args, plan.steps[k].args);
  }
  EXPECT_EQ(to_ipc(Plan{}), "; cost = 0 (unit cost)\n");
}

TEST(PddlPlanIo, ReadsFastDownwardAndValPlans) {
  const Plan fd = parse_ipc("; a comment\n(PICK Knife)\n\n  (place-in knife  bowl) ; trailing\n; cost = 2 (unit cost)\n");
  ASSERT_EQ(fd.steps.size(), 2u);
  EXPECT_EQ(fd.steps[0].text(), "(pick knife)");
  EXPECT_EQ(fd.steps[1].text(), "(place-in knife bowl)");
  const Plan val = parse_ipc("0.000: (pick knife) [1.000]\n1: (place-in knife bowl)\n");
  ASSERT_EQ(val.steps.size(), 2u);
  EXPECT_EQ(val.steps[1].args, (std::vector<std::string>{"knife", "bowl"}));
}

TEST(PddlPlanIo, MalformedLinesNameSourceAndLine) {
  for (const std::string& bad : std::vector<std::string>{"(pick knife)\npick knife\n", "(pick knife)\n(pick knife\n",
                                 "(pick knife)\n(pick (knife))\n", "(pick knife)\n() \n", "(pick knife)\n(a) b\n"}) {
    try {
      parse_ipc(bad, "sas_plan");
      ADD_FAILURE() << "no error for " << bad;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.source, "sas_plan");
      EXPECT_EQ(e.line, 2) << e.what();
    }
  }
}

TEST(PddlPlanIo, ReadPlanFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("affctx_pddl_plan_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "sas_plan") << "(pick knife)\n; cost = 1 (unit cost)\n";
  EXPECT_EQ(read_plan(dir / "sas_plan").cost(), 1u);
  EXPECT_THROW(read_plan(dir / "none"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace affctx::pddl
