// One planning call, whichever planner: the built-in search (pddl/) or Fast Downward when a user has it, and
// the validator on every plan it returns, so that a plan the arm runs has been replayed on the problem first.
#pragma once

#include <filesystem>
#include <string>

#include "pddl/pddl.h"

namespace affctx::arm {

enum class PlannerKind { kBuiltin, kFastDownward, kAuto };
// "builtin" | "fast-downward" | "auto" (Fast Downward when on PATH, else built in); else std::invalid_argument.
PlannerKind parse_planner(const std::string& name);

struct PlannerOptions {
  PlannerKind kind = PlannerKind::kBuiltin;
  pddl::SearchOptions search;                   // the built-in planner's
  bool optimal = true;                          // Fast Downward: astar(blind()) when true, lama-first when not
  std::filesystem::path work_dir = ".";         // Fast Downward's files (sas_plan, output.sas) go here
};

struct PlanningResult {
  pddl::SearchResult search;     // status, plan, counts, planner name
  pddl::Validation validation;   // of the plan (solved only)
  size_t ground_actions = 0, ground_facts = 0;
  double ground_seconds = 0;     // built in: grounding (search.seconds has the search)
};

// Plans the problem; domain_file / problem_file are the same texts on disk (Fast Downward reads files). A plan the
// validator rejects is std::runtime_error with its reason (a planner bug, or a domain outside what it reads).
// Fast Downward asked for but not on PATH is std::runtime_error saying so.
PlanningResult plan_problem(const pddl::Domain& domain, const pddl::Problem& problem,
                            const std::filesystem::path& domain_file, const std::filesystem::path& problem_file,
                            const PlannerOptions& options);

}  // namespace affctx::arm
