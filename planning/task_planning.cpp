#include "planning/task_planning.h"

#include <chrono>
#include <stdexcept>

namespace affctx::arm {

PlannerKind parse_planner(const std::string& name) {
  if (name == "builtin") return PlannerKind::kBuiltin;
  if (name == "fast-downward") return PlannerKind::kFastDownward;
  if (name == "auto") return PlannerKind::kAuto;
  throw std::invalid_argument("unknown planner '" + name + "' (builtin, fast-downward, auto)");
}

PlanningResult plan_problem(const pddl::Domain& domain, const pddl::Problem& problem,
                            const std::filesystem::path& domain_file, const std::filesystem::path& problem_file,
                            const PlannerOptions& options) {
  PlanningResult result;
  std::optional<std::filesystem::path> fast_downward;
  if (options.kind != PlannerKind::kBuiltin) {
    fast_downward = pddl::find_fast_downward();
    if (!fast_downward && options.kind == PlannerKind::kFastDownward)
      throw std::runtime_error("--planner fast-downward: neither fast-downward.py nor fast-downward is on PATH");
  }
  if (fast_downward) {
    result.search = pddl::run_fast_downward(*fast_downward, domain_file, problem_file,
                                            options.optimal ? "astar(blind())" : "lama-first", options.work_dir);
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    const pddl::GroundTask task = pddl::ground(domain, problem);
    result.ground_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.ground_actions = task.actions.size();
    result.ground_facts = task.facts.size();
    result.search = pddl::solve(task, options.search);
  }
  if (result.search.status == pddl::SearchStatus::kSolved) {
    result.validation = pddl::validate(domain, problem, result.search.plan);
    if (!result.validation.valid)
      throw std::runtime_error(result.search.planner + " returned a plan the validator rejects: " +
                               result.validation.reason);
  }
  return result;
}

}  // namespace affctx::arm
