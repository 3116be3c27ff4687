#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pddl/pddl.h"
#include "pddl_test_domains.h"

namespace affctx::pddl {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch directory with the tabletop task in it, and stand-in drivers: shell scripts that record their
// arguments and working directory and answer the way Fast Downward's driver does.
class PddlFastDownward : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("affctx_pddl_fd_" + std::to_string(::getpid()));
    fs::create_directories(dir / "work");
    std::ofstream(dir / "domain.pddl") << testing::kTabletopDomain;
    std::ofstream(dir / "problem.pddl") << testing::tabletop_problem("(in knife bowl)");
  }
  void TearDown() override { fs::remove_all(dir); }

  fs::path driver(const std::string& name, const std::string& body) const {
    const fs::path path = dir / name;
    std::ofstream(path) << "#!/bin/sh\nprintf '%s\\n' \"$@\" > args.txt\npwd > cwd.txt\n" << body << "\n";
    ::chmod(path.c_str(), 0755);
    return path;
  }
  SearchResult run(const fs::path& exe, const std::string& search = "astar(blind())") const {
    return run_fast_downward(exe, dir / "domain.pddl", dir / "problem.pddl", search, dir / "work");
  }

  fs::path dir;
};

TEST_F(PddlFastDownward, SolvedReadsThePlanAndStatistics) {
  const fs::path exe = driver("fd-solves", R"(printf '(pick knife)\n(place-in knife bowl)\n; cost = 2 (unit cost)\n' > sas_plan
echo "Expanded 3 state(s)."
echo "Generated 7 state(s)."
echo "Search time: 0.25s"
exit 0)");
  const SearchResult r = run(exe);
  ASSERT_EQ(r.status, SearchStatus::kSolved);
  EXPECT_EQ(r.plan.cost(), 2u);
  EXPECT_EQ(r.expanded, 3u);
  EXPECT_EQ(r.generated, 7u);
  EXPECT_DOUBLE_EQ(r.seconds, 0.25);
  EXPECT_EQ(r.planner, "fast-downward astar(blind())");
  EXPECT_EQ(slurp(dir / "work" / "args.txt"), fs::absolute(dir / "domain.pddl").string() + "\n" +
                                                  fs::absolute(dir / "problem.pddl").string() +
                                                  "\n--search\nastar(blind())\n");
  EXPECT_EQ(fs::canonical(slurp(dir / "work" / "cwd.txt").substr(0, slurp(dir / "work" / "cwd.txt").size() - 1)),
            fs::canonical(dir / "work"));
}

TEST_F(PddlFastDownward, AliasGoesBeforeTheFiles) {
  const fs::path exe = driver("fd-alias", "printf '(pick knife)\\n' > sas_plan");
  ASSERT_EQ(run(exe, "lama-first").status, SearchStatus::kSolved);
  EXPECT_EQ(slurp(dir / "work" / "args.txt"), "--alias\nlama-first\n" + fs::absolute(dir / "domain.pddl").string() +
                                                  "\n" + fs::absolute(dir / "problem.pddl").string() + "\n");
}

TEST_F(PddlFastDownward, ExitCodes) {
  const SearchResult proved = run(driver("fd-11", "exit 11"));
  EXPECT_EQ(proved.status, SearchStatus::kUnsolvable);
  EXPECT_NE(proved.message.find("exit 11"), std::string::npos);
  EXPECT_EQ(run(driver("fd-10", "exit 10")).status, SearchStatus::kUnsolvable);
  EXPECT_EQ(run(driver("fd-12-exhausted", "echo 'Completely explored state space -- no solution!'; exit 12")).status,
            SearchStatus::kUnsolvable);
  EXPECT_EQ(run(driver("fd-12", "exit 12")).status, SearchStatus::kLimit);
  const SearchResult timeout = run(driver("fd-23", "exit 23"));
  EXPECT_EQ(timeout.status, SearchStatus::kLimit);
  EXPECT_NE(timeout.message.find("search out of time"), std::string::npos);
  try {
    run(driver("fd-31", "echo 'translate: something broke'; exit 31"));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exit code 31"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("something broke"), std::string::npos) << e.what();
  }
}

TEST_F(PddlFastDownward, StalePlanIsNotRead) {
  std::ofstream(dir / "work" / "sas_plan") << "(pick knife)\n";
  EXPECT_THROW(run(driver("fd-no-plan", "exit 0")), std::runtime_error);
}

TEST_F(PddlFastDownward, FoundOnPath) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  fs::create_directories(dir / "bin");
  const fs::path plain = dir / "bin" / "fast-downward";
  std::ofstream(plain) << "#!/bin/sh\n";
  ::chmod(plain.c_str(), 0755);
  ::setenv("PATH", (dir / "bin").c_str(), 1);
  EXPECT_EQ(find_fast_downward(), plain);
  const fs::path py = dir / "bin" / "fast-downward.py";
  std::ofstream(py) << "#!/bin/sh\n";
  ::chmod(py.c_str(), 0644);  // not executable: skipped
  EXPECT_EQ(find_fast_downward(), plain);
  ::chmod(py.c_str(), 0755);
  EXPECT_EQ(find_fast_downward(), py);
  ::setenv("PATH", (dir / "nothing").c_str(), 1);
  EXPECT_FALSE(find_fast_downward().has_value());
  ::setenv("PATH", saved.c_str(), 1);
}

// The real planner, where a user has it: its optimal plan is as long as the built-in one and valid.
TEST_F(PddlFastDownward, RealFastDownwardAgreesWithTheBuiltinPlanner) {
  const auto exe = find_fast_downward();
  if (!exe) GTEST_SKIP() << "fast-downward not on PATH";
  const Domain d = read_domain(dir / "domain.pddl");
  const Problem p = read_problem(dir / "problem.pddl", d);
  const SearchResult fd = run(*exe);
  ASSERT_EQ(fd.status, SearchStatus::kSolved) << fd.message;
  EXPECT_TRUE(validate(d, p, fd.plan).valid);
  EXPECT_EQ(fd.plan.cost(), solve(ground(d, p)).plan.cost());
  const SearchResult lama = run(*exe, "lama-first");
  ASSERT_EQ(lama.status, SearchStatus::kSolved) << lama.message;
  EXPECT_TRUE(validate(d, p, lama.plan).valid);
}

}  // namespace
}  // namespace affctx::pddl
