// Delete-relaxation heuristics for the built-in search: h_max (admissible), h_add and h_FF (with preferred
// operators: the relaxed plan's actions applicable in the state). Negative preconditions and goals are ignored,
// as the standard relaxation does, so an infinite value proves the state a dead end. Requires a GroundTask whose
// facts index its actions and goal; unit action costs.
#pragma once

#include <climits>
#include <cstdint>
#include <vector>

#include "pddl/pddl.h"

namespace affctx::pddl {

class RelaxedHeuristic {
 public:
  enum class Kind { kMax, kAdd, kFF };
  static constexpr int kInfinity = INT_MAX;

  RelaxedHeuristic(const GroundTask& task, Kind kind);
  // `state` is a bitset over task.facts (bit f of word f / 64). `preferred` (kFF only, may be null) receives the
  // relaxed plan's applicable actions.
  int evaluate(const uint64_t* state, std::vector<int>* preferred = nullptr);

 private:
  const GroundTask& task_;
  Kind kind_;
  size_t words_;
  std::vector<std::vector<int>> users_;          // fact -> actions with it in pre_true
  std::vector<std::vector<int>> goal_users_;     // fact -> goal conjuncts with it in must_true
  std::vector<int> no_precondition_;             // actions with an empty pre_true
  std::vector<int> precondition_count_;          // action -> pre_true.size()
  // Per evaluation, sized once.
  std::vector<int> cost_, supporter_, missing_, accumulated_, conjunct_missing_;
  std::vector<char> marked_fact_, marked_action_;
  std::vector<std::vector<Fact>> buckets_;
};

}  // namespace affctx::pddl
