// The built-in planner: A* (blind or h_max, optimal for unit costs) and eager greedy best-first search (h_add, or
// h_FF with a second queue for states reached by preferred operators). States are bitsets over the task's facts,
// stored back to back and deduplicated through a hash set of their ids.
#include <algorithm>
#include <chrono>
#include <queue>
#include <stdexcept>
#include <unordered_set>

#include "pddl/heuristic.h"
#include "pddl/pddl.h"

namespace affctx::pddl {

Algorithm parse_algorithm(const std::string& name) {
  if (name == "astar-blind") return Algorithm::kAstarBlind;
  if (name == "astar" || name == "astar-hmax") return Algorithm::kAstarHmax;
  if (name == "greedy" || name == "greedy-ff") return Algorithm::kGreedyHff;
  if (name == "greedy-add") return Algorithm::kGreedyHadd;
  throw std::invalid_argument("unknown planner algorithm '" + name +
                              "' (expected astar-blind, astar, astar-hmax, greedy, greedy-ff or greedy-add)");
}

std::string algorithm_name(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kAstarBlind: return "astar-blind";
    case Algorithm::kAstarHmax: return "astar-hmax";
    case Algorithm::kGreedyHadd: return "greedy-add";
    case Algorithm::kGreedyHff: return "greedy-ff";
  }
  return "unknown";
}

bool is_optimal(Algorithm algorithm) {
  return algorithm == Algorithm::kAstarBlind || algorithm == Algorithm::kAstarHmax;
}

std::string status_name(SearchStatus status) {
  switch (status) {
    case SearchStatus::kSolved: return "solved";
    case SearchStatus::kUnsolvable: return "unsolvable";
    case SearchStatus::kLimit: return "search limit";
  }
  return "unknown";
}

namespace {

bool test(const uint64_t* s, Fact f) { return (s[f >> 6] >> (f & 63)) & 1u; }

// Every distinct state seen, as an id; the bitsets live in one array so a state costs `words` integers.
class StateRegistry {
 public:
  explicit StateRegistry(size_t words) : words_(std::max<size_t>(words, 1)), ids_(1024, Hash{this}, Equal{this}) {}
  StateRegistry(const StateRegistry&) = delete;  // the hash set's functors point at this object
  StateRegistry& operator=(const StateRegistry&) = delete;
  size_t words() const { return words_; }
  const uint64_t* get(int id) const { return data_.data() + size_t(id) * words_; }
  size_t size() const { return data_.size() / words_; }
  // The id of `state`, registering it when new.
  std::pair<int, bool> insert(const std::vector<uint64_t>& state) {
    data_.insert(data_.end(), state.begin(), state.end());
    const int id = int(size() - 1);
    const auto [it, added] = ids_.insert(id);
    if (!added) data_.resize(data_.size() - words_);
    return {*it, added};
  }

 private:
  struct Hash {
    const StateRegistry* r;
    size_t operator()(int id) const {
      const uint64_t* s = r->get(id);
      uint64_t h = 0x9e3779b97f4a7c15ull;
      for (size_t k = 0; k < r->words_; ++k) {
        h ^= s[k] + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h *= 0xff51afd7ed558ccdull;
      }
      return size_t(h ^ (h >> 33));
    }
  };
  struct Equal {
    const StateRegistry* r;
    bool operator()(int a, int b) const { return std::equal(r->get(a), r->get(a) + r->words_, r->get(b)); }
  };
  size_t words_;
  std::vector<uint64_t> data_;
  std::unordered_set<int, Hash, Equal> ids_;
};

class Search {
 public:
  Search(const GroundTask& task, const SearchOptions& options)
      : task_(task), options_(options), registry_((task.facts.size() + 63) / 64), by_first_(task.facts.size()) {
    // Successors are found through each action's first precondition fact, so only actions whose trigger is true
    // in the state are checked in full.
    for (size_t a = 0; a < task.actions.size(); ++a) {
      const auto& pre = task.actions[a].pre_true;
      if (pre.empty()) always_.push_back(int(a));
      else by_first_[pre.front()].push_back(int(a));
    }
  }

  SearchResult run() {
    const auto start = std::chrono::steady_clock::now();
    start_ = start;
    SearchResult r = solve_task();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.planner = "builtin " + algorithm_name(options_.algorithm);
    r.expanded = expanded_;
    r.generated = generated_;
    return r;
  }

 private:
  struct Node {
    int parent = -1, action = -1, g = 0, h = 0;
    bool closed = false;
  };

  SearchResult solve_task() {
    SearchResult r;
    if (task_.goal.empty()) return unsolvable("the goal can never hold (it grounds to false)");
    std::vector<uint64_t> init(registry_.words(), 0);
    for (Fact f : task_.init) init[f >> 6] |= uint64_t(1) << (f & 63);
    {
      RelaxedHeuristic hmax(task_, RelaxedHeuristic::Kind::kMax);
      if (hmax.evaluate(init.data()) == RelaxedHeuristic::kInfinity)
        return unsolvable("the goal is unreachable even in the delete relaxation");
    }
    switch (options_.algorithm) {
      case Algorithm::kAstarBlind: return astar(init, nullptr);
      case Algorithm::kAstarHmax: {
        RelaxedHeuristic h(task_, RelaxedHeuristic::Kind::kMax);
        return astar(init, &h);
      }
      case Algorithm::kGreedyHadd: {
        RelaxedHeuristic h(task_, RelaxedHeuristic::Kind::kAdd);
        return greedy(init, h, false);
      }
      case Algorithm::kGreedyHff: {
        RelaxedHeuristic h(task_, RelaxedHeuristic::Kind::kFF);
        return greedy(init, h, true);
      }
    }
    return r;
  }

  static SearchResult unsolvable(const std::string& why) {
    SearchResult r;
    r.status = SearchStatus::kUnsolvable;
    r.message = why;
    return r;
  }

  SearchResult exhausted() const {
    return unsolvable("no plan exists: all " + std::to_string(registry_.size()) +
                      " reachable states were searched (only relaxation dead ends pruned)");
  }

  // kLimit when a limit is hit, checked every few expansions so the clock costs nothing noticeable.
  std::optional<SearchResult> over_limit() const {
    std::string why;
    if (expanded_ >= options_.max_expansions) {
      why = "gave up after " + std::to_string(expanded_) + " expansions (max_expansions)";
    } else if (expanded_ % 128 == 0 &&
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() > options_.max_seconds) {
      why = "gave up after " + std::to_string(options_.max_seconds) + " s (max_seconds)";
    } else {
      return std::nullopt;
    }
    SearchResult r;
    r.status = SearchStatus::kLimit;
    r.message = why;
    return r;
  }

  bool is_goal(const uint64_t* s) const {
    for (const GoalConjunct& c : task_.goal) {
      if (std::all_of(c.must_true.begin(), c.must_true.end(), [&](Fact f) { return test(s, f); }) &&
          std::none_of(c.must_false.begin(), c.must_false.end(), [&](Fact f) { return test(s, f); }))
        return true;
    }
    return false;
  }

  bool applicable(const GroundAction& a, const uint64_t* s) const {
    for (Fact f : a.pre_true)
      if (!test(s, f)) return false;
    for (Fact f : a.pre_false)
      if (test(s, f)) return false;
    return true;
  }

  // Calls visit(action, successor) for every applicable action; `scratch` holds the successor.
  template <typename Visit>
  void successors(int id, std::vector<uint64_t>& scratch, Visit&& visit) {
    auto try_action = [&](int a) {
      const GroundAction& action = task_.actions[a];
      const uint64_t* s = registry_.get(id);
      if (!applicable(action, s)) return;
      scratch.assign(s, s + registry_.words());
      for (Fact f : action.del) scratch[f >> 6] &= ~(uint64_t(1) << (f & 63));
      for (Fact f : action.add) scratch[f >> 6] |= uint64_t(1) << (f & 63);
      ++generated_;
      visit(a, scratch);
    };
    for (int a : always_) try_action(a);
    for (size_t w = 0; w < registry_.words(); ++w) {
      uint64_t bits = registry_.get(id)[w];
      while (bits) {
        const int f = int(w * 64) + __builtin_ctzll(bits);
        bits &= bits - 1;
        for (int a : by_first_[f]) try_action(a);
      }
    }
  }

  SearchResult solved(int goal) const {
    SearchResult r;
    r.status = SearchStatus::kSolved;
    for (int id = goal; nodes_[id].parent >= 0; id = nodes_[id].parent) {
      const GroundAction& a = task_.actions[nodes_[id].action];
      r.plan.steps.push_back(PlanStep{a.name, a.args});
    }
    std::reverse(r.plan.steps.begin(), r.plan.steps.end());
    return r;
  }

  // A* with reopening (h_max is consistent, so it never happens there, but correctness does not rely on it).
  SearchResult astar(const std::vector<uint64_t>& init, RelaxedHeuristic* h) {
    struct Entry {
      int f, h;
      size_t order;
      int id, g;
      bool operator>(const Entry& o) const {
        if (f != o.f) return f > o.f;
        if (h != o.h) return h > o.h;
        return order < o.order;  // among equals the newest first: digs towards a goal
      }
    };
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
    size_t order = 0;
    const int root = registry_.insert(init).first;
    nodes_.resize(registry_.size());
    nodes_[root].h = h ? h->evaluate(registry_.get(root)) : 0;
    open.push({nodes_[root].h, nodes_[root].h, order++, root, 0});
    std::vector<uint64_t> scratch;
    while (!open.empty()) {
      const Entry e = open.top();
      open.pop();
      Node& node = nodes_[e.id];
      if (node.closed || e.g != node.g) continue;  // stale entry
      if (is_goal(registry_.get(e.id))) return solved(e.id);
      if (auto limit = over_limit()) return *limit;
      node.closed = true;
      ++expanded_;
      const int g = e.g + 1;
      successors(e.id, scratch, [&](int a, const std::vector<uint64_t>& s) {
        const auto [id, added] = registry_.insert(s);
        if (added) {
          nodes_.emplace_back();
          nodes_[id].h = h ? h->evaluate(registry_.get(id)) : 0;
        } else if (g >= nodes_[id].g) {
          return;
        }
        Node& child = nodes_[id];
        if (child.h == RelaxedHeuristic::kInfinity) return;  // a dead end: no plan passes through it
        child.parent = e.id;
        child.action = a;
        child.g = g;
        child.closed = false;
        open.push({g + child.h, child.h, order++, id, g});
      });
    }
    return exhausted();
  }

  // Eager greedy best-first search. With preferred operators, states reached by one also enter a second queue;
  // the queues alternate, and each improvement of the best h grants the preferred queue 1000 extra turns, as
  // Fast Downward's boosting does.
  SearchResult greedy(const std::vector<uint64_t>& init, RelaxedHeuristic& h, bool use_preferred) {
    struct Entry {
      int h;
      size_t order;
      int id;
      bool operator>(const Entry& o) const { return h != o.h ? h > o.h : order > o.order; }
    };
    using Queue = std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>>;
    Queue regular, preferred_queue;
    size_t order = 0;
    std::vector<std::vector<int>> preferred_of;  // per state, until it is expanded
    std::vector<int> preferred;
    std::vector<char> is_preferred(task_.actions.size(), 0);

    const int root = registry_.insert(init).first;
    nodes_.resize(1);
    preferred_of.resize(1);
    nodes_[root].h = h.evaluate(registry_.get(root), use_preferred ? &preferred_of[root] : nullptr);
    if (is_goal(registry_.get(root))) return solved(root);
    regular.push({nodes_[root].h, order++, root});
    int best_h = nodes_[root].h, boost = 0;
    bool take_preferred = false;
    std::vector<uint64_t> scratch;
    while (!regular.empty() || !preferred_queue.empty()) {
      Queue* q = &regular;
      if (!preferred_queue.empty() && (regular.empty() || boost > 0 || take_preferred)) q = &preferred_queue;
      if (q == &preferred_queue && boost > 0) --boost;
      take_preferred = !take_preferred;
      const Entry e = q->top();
      q->pop();
      if (nodes_[e.id].closed) continue;
      if (auto limit = over_limit()) return *limit;
      nodes_[e.id].closed = true;
      ++expanded_;
      std::vector<int> mine;
      mine.swap(preferred_of[e.id]);
      for (int a : mine) is_preferred[a] = 1;
      std::optional<int> goal;
      successors(e.id, scratch, [&](int a, const std::vector<uint64_t>& s) {
        if (goal) return;
        const auto [id, added] = registry_.insert(s);
        if (!added) return;
        nodes_.emplace_back();
        preferred_of.emplace_back();
        Node& child = nodes_[id];
        child.parent = e.id;
        child.action = a;
        child.g = nodes_[e.id].g + 1;
        if (is_goal(registry_.get(id))) {
          goal = id;
          return;
        }
        child.h = h.evaluate(registry_.get(id), use_preferred ? &preferred : nullptr);
        if (child.h == RelaxedHeuristic::kInfinity) return;
        if (use_preferred) preferred_of[id] = preferred;
        if (child.h < best_h) {
          best_h = child.h;
          if (use_preferred) boost += 1000;
        }
        regular.push({child.h, order, id});
        if (is_preferred[a]) preferred_queue.push({child.h, order, id});
        ++order;
      });
      for (int a : mine) is_preferred[a] = 0;
      if (goal) return solved(*goal);
    }
    return exhausted();
  }

  const GroundTask& task_;
  SearchOptions options_;
  StateRegistry registry_;
  std::vector<std::vector<int>> by_first_;
  std::vector<int> always_;
  std::vector<Node> nodes_;
  size_t expanded_ = 0, generated_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

SearchResult solve(const GroundTask& task, const SearchOptions& options) { return Search(task, options).run(); }

}  // namespace affctx::pddl
