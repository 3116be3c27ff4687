// PDDL for the arm's symbolic layer: the parsed domain and problem (the subset below), the grounded task, the
// built-in planner, IPC plan files, a validator that replays any planner's plan, and Fast Downward when a user
// has it on PATH.
//
// The subset: (:requirements :strips :typing :negative-preconditions :equality :disjunctive-preconditions
// :existential-preconditions :universal-preconditions), types with a hierarchy rooted at `object`, :constants,
// :predicates, and actions whose preconditions and goals are formulas (and, or, not, imply, exists, forall,
// atoms, =) and whose effects are conjunctions of literals. Anything else (conditional effects, numeric fluents,
// durative actions, derived predicates, `either` types, ...) is a ParseError with the file, line and column.
// Every action costs 1.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace affctx::pddl {

// A text outside the subset, or malformed: "<source>:<line>:<column>: <message>".
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& source, int line, int column, const std::string& message);
  std::string source;
  int line = 0, column = 0;
};

struct TypedName {
  std::string name, type = "object";  // names lower-cased (PDDL is case-insensitive); variables keep their '?'
};

// A predicate applied to arguments: constants / objects, or ?variables inside schemas and quantifiers.
struct Atom {
  std::string predicate;
  std::vector<std::string> args;
  std::string text() const;  // "(in knife bowl)"
  bool operator==(const Atom& other) const { return predicate == other.predicate && args == other.args; }
  bool operator<(const Atom& other) const;
};

struct Formula {
  enum class Kind { kTrue, kAtom, kEquals, kNot, kAnd, kOr, kImply, kExists, kForall };
  Kind kind = Kind::kTrue;
  Atom atom;                          // kAtom; kEquals uses atom.args (two terms)
  std::vector<Formula> children;      // kNot: one; kImply: two; kAnd / kOr: any; kExists / kForall: one body
  std::vector<TypedName> variables;   // kExists / kForall
};

struct Literal {
  Atom atom;
  bool positive = true;
};

struct ActionSchema {
  std::string name;
  std::vector<TypedName> parameters;
  Formula precondition;           // kTrue when absent
  std::vector<Literal> effect;    // a conjunction of literals
};

struct PredicateSignature {
  std::string name;
  std::vector<TypedName> parameters;
};

struct Domain {
  std::string name;
  std::vector<std::string> requirements;  // as written, without the ':'
  std::vector<TypedName> types;           // each declared type and its parent ("object" at the root)
  std::vector<TypedName> constants;
  std::vector<PredicateSignature> predicates;
  std::vector<ActionSchema> actions;
};

struct Problem {
  std::string name, domain_name;
  std::vector<TypedName> objects;
  std::vector<Atom> init;                 // ground atoms, true at the start (closed world: all others false)
  Formula goal;
};

// Parse, checking names against the declarations: an undeclared predicate, type, object or variable, a wrong
// arity, a problem for another domain, or a goal/init atom over unknown objects is a ParseError.
Domain parse_domain(const std::string& text, const std::string& source = "domain");
Problem parse_problem(const std::string& text, const Domain& domain, const std::string& source = "problem");
// The same on files; errors name the file (a missing file is std::runtime_error naming it).
Domain read_domain(const std::filesystem::path& path);
Problem read_problem(const std::filesystem::path& path, const Domain& domain);

// ---- the grounded task -------------------------------------------------------------------------------------
using Fact = int;  // index into GroundTask::facts

struct GroundAction {
  std::string name;
  std::vector<std::string> args;
  std::vector<Fact> pre_true, pre_false;  // one disjunct of the schema's precondition (a schema whose precondition
                                          // has a disjunction grounds into one action per disjunct)
  std::vector<Fact> add, del;
  std::string text() const;  // "(pick knife)"
};

struct GoalConjunct {
  std::vector<Fact> must_true, must_false;
};

struct GroundTask {
  std::vector<Atom> facts;            // the atoms that can ever be true (reachable in the relaxation) or are in init
  std::vector<GroundAction> actions;  // relaxed-reachable actions only
  std::vector<Fact> init;             // facts true at the start
  std::vector<GoalConjunct> goal;     // the goal in disjunctive normal form: reached when any conjunct holds;
                                      // empty when the goal can never hold (grounded to false)
  std::vector<Atom> static_true;      // init atoms no action changes (kept out of `facts`, true throughout)
  std::optional<Fact> find(const Atom& ground_atom) const;
  size_t schema_groundings = 0;       // parameter bindings tried (before pruning), for the report
};

// Ground with the types, equality and static facts resolved; throws std::runtime_error when the task is too big
// (more than max_actions ground actions).
GroundTask ground(const Domain& domain, const Problem& problem, size_t max_actions = 2'000'000);

// ---- plans -------------------------------------------------------------------------------------------------
struct PlanStep {
  std::string action;
  std::vector<std::string> args;
  std::string text() const;  // "(pick knife)"
};

struct Plan {
  std::vector<PlanStep> steps;
  size_t cost() const { return steps.size(); }
};

// IPC format: one "(action arg ...)" per line, lower case, then "; cost = N (unit cost)".
std::string to_ipc(const Plan& plan);
// Reads IPC plans (Fast Downward's sas_plan, VAL's input): ';' comments and blank lines skipped, names lower-cased;
// a malformed line is a ParseError naming source and line.
Plan parse_ipc(const std::string& text, const std::string& source = "plan");
Plan read_plan(const std::filesystem::path& path);

// ---- the built-in planner ----------------------------------------------------------------------------------
enum class Algorithm {
  kAstarBlind,   // A*, h = 0 (optimal)
  kAstarHmax,    // A*, h_max (admissible: optimal)
  kGreedyHadd,   // greedy best-first, h_add (fast, not optimal)
  kGreedyHff,    // greedy best-first, h_FF with preferred operators (fast, not optimal)
};
// "astar-blind" | "astar" (= astar-hmax) | "astar-hmax" | "greedy" (= greedy-ff) | "greedy-ff" | "greedy-add";
// another name is std::invalid_argument listing these.
Algorithm parse_algorithm(const std::string& name);
std::string algorithm_name(Algorithm algorithm);
bool is_optimal(Algorithm algorithm);

struct SearchOptions {
  Algorithm algorithm = Algorithm::kAstarHmax;
  size_t max_expansions = 5'000'000;
  double max_seconds = 60;
};

enum class SearchStatus {
  kSolved,
  kUnsolvable,  // proven: the relaxation never reaches the goal, or the whole reachable space was searched
  kLimit,       // gave up at max_expansions / max_seconds: nothing proven
};
std::string status_name(SearchStatus status);  // "solved" | "unsolvable" | "search limit"

struct SearchResult {
  SearchStatus status = SearchStatus::kLimit;
  Plan plan;                     // kSolved only
  size_t expanded = 0, generated = 0;
  double seconds = 0;            // search alone (not parsing or grounding)
  std::string planner;           // "builtin astar-hmax", "fast-downward astar(blind())", ...
  std::string message;           // why, for kUnsolvable / kLimit
};

SearchResult solve(const GroundTask& task, const SearchOptions& options = {});

// ---- validation --------------------------------------------------------------------------------------------
struct Validation {
  bool valid = false;
  int failed_step = -1;          // 0-based step whose action is unknown or whose precondition fails; -1 otherwise
  std::string reason;            // "step 2 (place-in knife bowl): precondition (empty bowl) is false", "goal not
                                 // reached: ...", or "" when valid
  std::vector<Atom> final_state; // every true atom after the last applicable step (static ones included), sorted
};

// Replays `plan` on the grounded problem from its initial state: each step names an action of the domain with
// objects of the problem, its precondition holds (checked on the schema's formula, so any disjunct is fine), and
// the goal formula holds at the end.
Validation validate(const Domain& domain, const Problem& problem, const Plan& plan);

// ---- Fast Downward -----------------------------------------------------------------------------------------
// fast-downward.py, then fast-downward, on PATH; nullopt when neither is.
std::optional<std::filesystem::path> find_fast_downward();

// Runs `executable domain problem --search SEARCH` in work_dir (its sas_plan and output.sas stay there), reads
// the plan. Fast Downward's proofs that no plan exists (exit 10 translator, 11 search, or 12 after a complete
// search explored the whole space) give kUnsolvable; 12 otherwise and out of memory / time (20-24) give kLimit;
// another failure is std::runtime_error with the end of its output. search: "astar(blind())" (any search
// expression, passed as --search after the files) or "lama-first" (a name without parentheses: --alias, before).
SearchResult run_fast_downward(const std::filesystem::path& executable, const std::filesystem::path& domain,
                               const std::filesystem::path& problem, const std::string& search,
                               const std::filesystem::path& work_dir);

}  // namespace affctx::pddl
