#include "pddl/heuristic.h"

#include <algorithm>

namespace affctx::pddl {

namespace {
bool test(const uint64_t* state, Fact f) { return (state[f >> 6] >> (f & 63)) & 1u; }
}  // namespace

RelaxedHeuristic::RelaxedHeuristic(const GroundTask& task, Kind kind)
    : task_(task),
      kind_(kind),
      words_((task.facts.size() + 63) / 64),
      users_(task.facts.size()),
      goal_users_(task.facts.size()) {
  for (size_t a = 0; a < task.actions.size(); ++a) {
    for (Fact f : task.actions[a].pre_true) users_[f].push_back(int(a));
    if (task.actions[a].pre_true.empty()) no_precondition_.push_back(int(a));
  }
  for (size_t c = 0; c < task.goal.size(); ++c)
    for (Fact f : task.goal[c].must_true) goal_users_[f].push_back(int(c));
  cost_.resize(task.facts.size());
  supporter_.resize(task.facts.size());
  marked_fact_.resize(task.facts.size());
  for (const GroundAction& a : task.actions) precondition_count_.push_back(int(a.pre_true.size()));
  missing_.resize(task.actions.size());
  accumulated_.resize(task.actions.size());
  marked_action_.resize(task.actions.size());
  conjunct_missing_.resize(task.goal.size());
}

int RelaxedHeuristic::evaluate(const uint64_t* state, std::vector<int>* preferred) {
  if (preferred) preferred->clear();
  const bool additive = kind_ != Kind::kMax;
  std::fill(cost_.begin(), cost_.end(), kInfinity);
  std::fill(supporter_.begin(), supporter_.end(), -1);
  missing_ = precondition_count_;
  std::fill(accumulated_.begin(), accumulated_.end(), 0);
  int best = kInfinity, best_conjunct = -1;
  for (size_t c = 0; c < task_.goal.size(); ++c) {
    conjunct_missing_[c] = int(task_.goal[c].must_true.size());
    if (conjunct_missing_[c] == 0) best = 0, best_conjunct = int(c);
  }
  if (best == 0) return 0;

  // Unit costs make every cost a small integer: a bucket queue (one list per cost) replaces a heap.
  for (auto& bucket : buckets_) bucket.clear();
  auto improve = [&](Fact f, int c, int by) {
    if (c >= cost_[f]) return;
    cost_[f] = c, supporter_[f] = by;
    if (size_t(c) >= buckets_.size()) buckets_.resize(size_t(c) + 1);
    buckets_[c].push_back(f);
  };
  for (size_t w = 0; w < words_; ++w) {
    for (uint64_t bits = state[w]; bits; bits &= bits - 1) improve(Fact(w * 64 + __builtin_ctzll(bits)), 0, -1);
  }
  for (int a : no_precondition_)
    for (Fact f : task_.actions[a].add) improve(f, 1, a);

  for (size_t c = 0; c < buckets_.size(); ++c) {
    // Every fact still open costs at least c, so no unfinished conjunct can beat a finished one below c
    // (h_max finishes its cheapest conjunct first).
    if (int(c) >= best) break;
    // Facts are appended to later buckets only, so this one is stable while it is read.
    for (size_t k = 0; k < buckets_[c].size(); ++k) {
      const Fact f = buckets_[c][k];
      if (int(c) > cost_[f]) continue;  // queued again at a lower cost, already done
      for (int g : goal_users_[f]) {
        if (--conjunct_missing_[g] > 0) continue;
        int value = 0;
        for (Fact x : task_.goal[g].must_true) value = additive ? value + cost_[x] : std::max(value, cost_[x]);
        if (value < best) best = value, best_conjunct = g;
      }
      for (int a : users_[f]) {
        accumulated_[a] = additive ? accumulated_[a] + int(c) : std::max(accumulated_[a], int(c));
        if (--missing_[a] > 0) continue;
        for (Fact g : task_.actions[a].add) improve(g, accumulated_[a] + 1, a);
      }
    }
    if (kind_ == Kind::kMax && best != kInfinity) break;
  }
  if (best == kInfinity || kind_ != Kind::kFF) return best;

  // h_FF: the actions of the relaxed plan read off the h_add supporters of the best conjunct.
  std::fill(marked_fact_.begin(), marked_fact_.end(), 0);
  std::fill(marked_action_.begin(), marked_action_.end(), 0);
  std::vector<Fact> open(task_.goal[best_conjunct].must_true);
  int plan_length = 0;
  while (!open.empty()) {
    const Fact f = open.back();
    open.pop_back();
    if (marked_fact_[f] || cost_[f] == 0) continue;
    marked_fact_[f] = 1;
    const int a = supporter_[f];
    if (marked_action_[a]) continue;
    marked_action_[a] = 1;
    ++plan_length;
    const GroundAction& action = task_.actions[a];
    for (Fact p : action.pre_true) open.push_back(p);
    if (preferred && std::all_of(action.pre_true.begin(), action.pre_true.end(), [&](Fact p) { return cost_[p] == 0; }) &&
        std::none_of(action.pre_false.begin(), action.pre_false.end(), [&](Fact p) { return test(state, p); }))
      preferred->push_back(a);
  }
  return plan_length;
}

}  // namespace affctx::pddl
