// The built-in PDDL planner on a generated tabletop family: N objects (a third of them containers, the rest
// items stacked in towers of three), ten action schemas of 1-3 parameters (pick, unstack, put-down, place-on,
// place-in, take-out, transfer, open, close, wipe) with a static predicate (fits), equality and a negative
// precondition (only clean items go into a container). The goal puts every other item into a container it fits
// and closes all containers. Timed: parse + ground + search, optimal (A* h_max) and greedy (h_FF, preferred
// operators); counters give the parts. Optimal search gives up after 30 s (an error row, not a time).
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "pddl/pddl.h"

namespace affctx::pddl {
namespace {

const char* const kDomain = R"(
(define (domain tabletop-bench)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types item container - object)
  (:predicates (on-table ?i - item) (on ?i - item ?j - item) (clear ?i - item) (holding ?i - item) (hand-empty)
               (in ?i - item ?c - container) (open ?c - container) (closed ?c - container)
               (fits ?i - item ?c - container) (dirty ?i - item))
  (:action pick :parameters (?i - item)
    :precondition (and (on-table ?i) (clear ?i) (hand-empty))
    :effect (and (holding ?i) (not (on-table ?i)) (not (clear ?i)) (not (hand-empty))))
  (:action unstack :parameters (?i - item ?j - item)
    :precondition (and (on ?i ?j) (clear ?i) (hand-empty))
    :effect (and (holding ?i) (clear ?j) (not (on ?i ?j)) (not (clear ?i)) (not (hand-empty))))
  (:action put-down :parameters (?i - item)
    :precondition (holding ?i)
    :effect (and (on-table ?i) (clear ?i) (hand-empty) (not (holding ?i))))
  (:action place-on :parameters (?i - item ?j - item)
    :precondition (and (holding ?i) (clear ?j) (not (= ?i ?j)))
    :effect (and (on ?i ?j) (clear ?i) (hand-empty) (not (holding ?i)) (not (clear ?j))))
  (:action place-in :parameters (?i - item ?c - container)
    :precondition (and (holding ?i) (open ?c) (fits ?i ?c) (not (dirty ?i)))
    :effect (and (in ?i ?c) (hand-empty) (not (holding ?i))))
  (:action take-out :parameters (?i - item ?c - container)
    :precondition (and (in ?i ?c) (open ?c) (hand-empty))
    :effect (and (holding ?i) (not (in ?i ?c)) (not (hand-empty))))
  (:action transfer :parameters (?i - item ?from - container ?to - container)
    :precondition (and (in ?i ?from) (open ?from) (open ?to) (fits ?i ?to) (hand-empty) (not (= ?from ?to)))
    :effect (and (in ?i ?to) (not (in ?i ?from))))
  (:action open :parameters (?c - container)
    :precondition (and (closed ?c) (hand-empty))
    :effect (and (open ?c) (not (closed ?c))))
  (:action close :parameters (?c - container)
    :precondition (and (open ?c) (hand-empty))
    :effect (and (closed ?c) (not (open ?c))))
  (:action wipe :parameters (?i - item)
    :precondition (and (holding ?i) (dirty ?i))
    :effect (not (dirty ?i))))
)";

struct Generated {
  std::string problem;
  int items = 0, containers = 0;
};

Generated generate(int objects) {
  Generated g;
  g.containers = std::max(1, objects / 3);
  g.items = objects - g.containers;
  std::string text = "(define (problem tabletop-" + std::to_string(objects) + ") (:domain tabletop-bench)\n (:objects";
  for (int i = 0; i < g.items; ++i) text += " i" + std::to_string(i);
  text += " - item";
  for (int c = 0; c < g.containers; ++c) text += " c" + std::to_string(c);
  text += " - container)\n (:init (hand-empty)";
  auto fits = [&](int i, int c) { return g.containers == 1 || (i + c) % 3 != 0; };
  for (int i = 0; i < g.items; ++i) {
    const std::string item = "i" + std::to_string(i);
    if (i % 3 == 0) text += " (on-table " + item + ")";
    else text += " (on " + item + " i" + std::to_string(i - 1) + ")";
    if (i % 3 == 2 || i == g.items - 1) text += " (clear " + item + ")";
    if (i % 4 == 1) text += " (dirty " + item + ")";
    for (int c = 0; c < g.containers; ++c)
      if (fits(i, c)) text += " (fits " + item + " c" + std::to_string(c) + ")";
  }
  for (int c = 0; c < g.containers; ++c) text += " (closed c" + std::to_string(c) + ")";
  text += ")\n (:goal (and";
  for (int i = 0; i < g.items; i += 2) {
    int c = i % g.containers;
    while (!fits(i, c)) c = (c + 1) % g.containers;
    text += " (in i" + std::to_string(i) + " c" + std::to_string(c) + ")";
  }
  for (int c = 0; c < g.containers; ++c) text += " (closed c" + std::to_string(c) + ")";
  g.problem = text + ")))\n";
  return g;
}

void run(benchmark::State& state, Algorithm algorithm) {
  const int objects = int(state.range(0));
  const Generated g = generate(objects);
  const Domain domain = parse_domain(kDomain, "bench-domain");
  SearchOptions options;
  options.algorithm = algorithm;
  options.max_seconds = 30;
  SearchResult result;
  GroundTask task;
  double ground_ms = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Problem problem = parse_problem(g.problem, domain, "bench-problem");
    task = ground(domain, problem);
    ground_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    result = solve(task, options);
    benchmark::DoNotOptimize(result.plan.steps.data());
  }
  if (result.status != SearchStatus::kSolved) state.SkipWithError((status_name(result.status) + ": " + result.message).c_str());
  state.counters["parse_ground_ms"] = ground_ms;
  state.counters["search_ms"] = result.seconds * 1e3;
  state.counters["expanded"] = double(result.expanded);
  state.counters["plan"] = double(result.plan.cost());
  state.counters["actions"] = double(task.actions.size());
  state.counters["facts"] = double(task.facts.size());
}

// Parsing the problem and grounding alone, for the largest size (the domain is parsed once, outside the loop).
void BM_PddlGround(benchmark::State& state) {
  const Generated g = generate(int(state.range(0)));
  const Domain domain = parse_domain(kDomain, "bench-domain");
  GroundTask task;
  for (auto _ : state) {
    task = ground(domain, parse_problem(g.problem, domain, "bench-problem"));
    benchmark::DoNotOptimize(task.actions.data());
  }
  state.counters["bindings"] = double(task.schema_groundings);
  state.counters["actions"] = double(task.actions.size());
  state.counters["facts"] = double(task.facts.size());
}
BENCHMARK(BM_PddlGround)->Arg(12)->ArgNames({"objects"})->Unit(benchmark::kMillisecond);

void BM_PddlOptimal(benchmark::State& state) { run(state, Algorithm::kAstarHmax); }
void BM_PddlGreedy(benchmark::State& state) { run(state, Algorithm::kGreedyHff); }
BENCHMARK(BM_PddlOptimal)->DenseRange(2, 12)->ArgNames({"objects"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PddlGreedy)->DenseRange(2, 12)->ArgNames({"objects"})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace affctx::pddl

BENCHMARK_MAIN();
