// Grounding: schemas and goal to ground actions and goal conjuncts over facts. Types, equality and static
// predicates are resolved here so the search never sees them; a relaxed (delete-free, negation-free) exploration
// from the initial state then drops every fact and action no plan could ever use.
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>

#include "pddl/pddl.h"
#include "pddl/types.h"

namespace affctx::pddl {

std::string GroundAction::text() const {
  std::string out = "(" + name;
  for (const std::string& a : args) out += " " + a;
  return out + ")";
}

std::optional<Fact> GroundTask::find(const Atom& ground_atom) const {
  for (size_t k = 0; k < facts.size(); ++k)
    if (facts[k] == ground_atom) return static_cast<Fact>(k);
  return std::nullopt;
}

namespace {

constexpr int kEquality = -1;                // Lit::predicate of "="
constexpr size_t kMaxDisjuncts = 100'000;    // DNF size beyond which a formula is rejected rather than expanded

// A literal over terms: an object index (>= 0) or schema parameter p encoded as -(p + 1).
struct Lit {
  int predicate = 0;
  std::vector<int> terms;
  bool positive = true;
  bool operator<(const Lit& o) const {
    if (predicate != o.predicate) return predicate < o.predicate;
    if (terms != o.terms) return terms < o.terms;
    return positive < o.positive;
  }
  bool operator==(const Lit& o) const {
    return predicate == o.predicate && terms == o.terms && positive == o.positive;
  }
  bool complements(const Lit& o) const { return predicate == o.predicate && terms == o.terms && positive != o.positive; }
};
using Conj = std::vector<Lit>;  // sorted, unique
using Dnf = std::vector<Conj>;  // {} is false, {{}} is true

bool is_param(int term) { return term < 0; }
int param_of(int term) { return -term - 1; }

// A ground atom as a hash key: predicate and object indices packed into a string.
std::string key_of(int predicate, const std::vector<int>& objects) {
  std::string key(sizeof(int) * (objects.size() + 1), '\0');
  std::copy_n(reinterpret_cast<const char*>(&predicate), sizeof(int), key.data());
  for (size_t k = 0; k < objects.size(); ++k)
    std::copy_n(reinterpret_cast<const char*>(&objects[k]), sizeof(int), key.data() + sizeof(int) * (k + 1));
  return key;
}

class Grounder {
 public:
  Grounder(const Domain& domain, const Problem& problem, size_t max_actions)
      : domain_(domain), problem_(problem), universe_(domain, &problem), max_actions_(max_actions) {
    for (size_t k = 0; k < domain.predicates.size(); ++k) predicate_index_[domain.predicates[k].name] = int(k);
    is_static_.assign(domain.predicates.size(), true);
    for (const ActionSchema& a : domain.actions)
      for (const Literal& l : a.effect) is_static_[predicate_index_.at(l.atom.predicate)] = false;
    for (const Atom& a : problem.init) {
      const int p = predicate_index_.at(a.predicate);
      std::vector<int> objects;
      for (const std::string& arg : a.args) objects.push_back(universe_.index(arg));
      if (is_static_[p]) {
        static_facts_.insert(key_of(p, objects));
        task_.static_true.push_back(a);
      } else {
        init_facts_.push_back(intern(p, objects));
      }
    }
    std::sort(task_.static_true.begin(), task_.static_true.end());
  }

  GroundTask run() {
    for (const ActionSchema& schema : domain_.actions) ground_schema(schema);
    explore_and_compact();
    ground_goal();
    return std::move(task_);
  }

 private:
  // ---- formulas to DNF ----
  int term(const std::string& name, const std::unordered_map<std::string, int>& env) const {
    if (!name.empty() && name[0] == '?') return env.at(name);
    return universe_.index(name);
  }

  // A literal once its terms are known: static and equality literals over objects alone are decided now.
  Dnf literal(const Lit& l) const {
    const bool ground = std::none_of(l.terms.begin(), l.terms.end(), is_param);
    std::optional<bool> value;
    if (l.predicate == kEquality) {
      if (l.terms[0] == l.terms[1]) value = true;
      else if (ground) value = false;
    } else if (ground && is_static_[l.predicate]) {
      value = static_facts_.count(key_of(l.predicate, l.terms)) > 0;
    }
    if (value) return (*value == l.positive) ? Dnf{Conj{}} : Dnf{};
    return Dnf{Conj{l}};
  }

  Dnf conjoin(const Dnf& a, const Dnf& b, const std::string& what) const {
    Dnf out;
    for (const Conj& x : a) {
      for (const Conj& y : b) {
        Conj merged;
        std::set_union(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(merged));
        bool contradictory = false;
        for (size_t k = 1; k < merged.size() && !contradictory; ++k)
          contradictory = merged[k].complements(merged[k - 1]);
        if (contradictory) continue;
        out.push_back(std::move(merged));
        if (out.size() > kMaxDisjuncts)
          throw std::runtime_error(what + ": the disjunctive normal form has more than " +
                                   std::to_string(kMaxDisjuncts) + " disjuncts");
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  Dnf disjoin(Dnf a, Dnf b, const std::string& what) const {
    for (Conj& c : b) a.push_back(std::move(c));
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    if (a.size() > kMaxDisjuncts)
      throw std::runtime_error(what + ": the disjunctive normal form has more than " + std::to_string(kMaxDisjuncts) +
                               " disjuncts");
    return a;
  }

  // Negations are pushed inward (`negated`), quantifiers expanded over the objects of their types. Recursion
  // follows the formula's depth, which the reader bounds.
  Dnf to_dnf(const Formula& f, bool negated, std::unordered_map<std::string, int>& env, const std::string& what) const {
    using K = Formula::Kind;
    switch (f.kind) {
      case K::kTrue:
        return negated ? Dnf{} : Dnf{Conj{}};
      case K::kAtom:
      case K::kEquals: {
        Lit l;
        l.predicate = f.kind == K::kEquals ? kEquality : predicate_index_.at(f.atom.predicate);
        for (const std::string& a : f.atom.args) l.terms.push_back(term(a, env));
        l.positive = !negated;
        return literal(l);
      }
      case K::kNot:
        return to_dnf(f.children[0], !negated, env, what);
      case K::kImply:  // a -> b is (not a) or b; negated, a and (not b)
        if (!negated)
          return disjoin(to_dnf(f.children[0], true, env, what), to_dnf(f.children[1], false, env, what), what);
        return conjoin(to_dnf(f.children[0], false, env, what), to_dnf(f.children[1], true, env, what), what);
      case K::kAnd:
      case K::kOr: {
        const bool conjunctive = (f.kind == K::kAnd) != negated;
        Dnf acc = conjunctive ? Dnf{Conj{}} : Dnf{};
        for (const Formula& c : f.children) {
          Dnf d = to_dnf(c, negated, env, what);
          acc = conjunctive ? conjoin(acc, d, what) : disjoin(std::move(acc), std::move(d), what);
          if (conjunctive && acc.empty()) break;
        }
        return acc;
      }
      case K::kExists:
      case K::kForall: {
        const bool conjunctive = (f.kind == K::kForall) != negated;
        Dnf acc = conjunctive ? Dnf{Conj{}} : Dnf{};
        std::vector<std::optional<int>> saved;
        for (const TypedName& v : f.variables) {
          const auto it = env.find(v.name);
          saved.push_back(it == env.end() ? std::nullopt : std::optional<int>(it->second));
        }
        // Every tuple of objects for the variables, odometer style.
        std::vector<const std::vector<int>*> domains;
        bool empty = false;
        for (const TypedName& v : f.variables) {
          domains.push_back(&universe_.objects_of(v.type));
          empty = empty || domains.back()->empty();
        }
        std::vector<size_t> at(f.variables.size(), 0);
        while (!empty) {
          for (size_t k = 0; k < f.variables.size(); ++k) env[f.variables[k].name] = (*domains[k])[at[k]];
          Dnf d = to_dnf(f.children[0], negated, env, what);
          acc = conjunctive ? conjoin(acc, d, what) : disjoin(std::move(acc), std::move(d), what);
          if (conjunctive && acc.empty()) break;
          size_t k = 0;
          while (k < at.size() && ++at[k] == domains[k]->size()) at[k++] = 0;
          if (k == at.size()) break;
        }
        for (size_t k = 0; k < f.variables.size(); ++k) {
          if (saved[k]) env[f.variables[k].name] = *saved[k];
          else env.erase(f.variables[k].name);
        }
        return acc;
      }
    }
    return Dnf{};
  }

  // ---- facts ----
  Fact intern(int predicate, const std::vector<int>& objects) {
    const auto [it, added] = fact_index_.emplace(key_of(predicate, objects), static_cast<Fact>(fact_atoms_.size()));
    if (added) {
      Atom a;
      a.predicate = domain_.predicates[predicate].name;
      for (int o : objects) a.args.push_back(universe_.objects()[o].name);
      fact_atoms_.push_back(std::move(a));
    }
    return it->second;
  }

  // ---- schemas ----
  void ground_schema(const ActionSchema& schema) {
    std::unordered_map<std::string, int> env;
    for (size_t k = 0; k < schema.parameters.size(); ++k) env[schema.parameters[k].name] = -int(k) - 1;
    const std::string what = "action " + schema.name;
    const Dnf pre = to_dnf(schema.precondition, false, env, what);

    size_t naive = 1;
    std::vector<const std::vector<int>*> domains;
    for (const TypedName& p : schema.parameters) {
      domains.push_back(&universe_.objects_of(p.type));
      naive *= domains.back()->size();
    }
    task_.schema_groundings += naive;
    if (naive == 0 || pre.empty()) return;

    std::vector<Lit> effect;
    for (const Literal& l : schema.effect) {
      Lit e;
      e.predicate = predicate_index_.at(l.atom.predicate);
      for (const std::string& a : l.atom.args) e.terms.push_back(term(a, env));
      e.positive = l.positive;
      effect.push_back(std::move(e));
    }
    const size_t n = schema.parameters.size();
    // Each disjunct is grounded on its own: its static and equality literals prune the bindings as soon as
    // their parameters are bound, so the full cross product is never built when they constrain it.
    std::vector<Pending> pending;
    for (const Conj& disjunct : pre) {
      const std::vector<int> order = parameter_order(disjunct, n);
      std::vector<int> level_of_param(n);
      for (size_t k = 0; k < n; ++k) level_of_param[order[k]] = int(k);
      std::vector<std::vector<const Lit*>> checks(n + 1);  // decided once the first `level` parameters are bound
      std::vector<const Lit*> fluents;
      for (const Lit& l : disjunct) {
        if (l.predicate != kEquality && !is_static_[l.predicate]) {
          fluents.push_back(&l);
          continue;
        }
        int level = 0;
        for (int t : l.terms)
          if (is_param(t)) level = std::max(level, level_of_param[param_of(t)] + 1);
        checks[level].push_back(&l);
      }
      bool satisfiable = std::all_of(checks[0].begin(), checks[0].end(), [&](const Lit* l) { return holds(*l, {}); });
      if (!satisfiable) continue;
      std::vector<int> binding(n, -1);
      std::vector<size_t> at(n, 0);
      size_t level = 0;
      // Depth-first over the parameters in `order`, iteratively: at[level] is the next candidate to try.
      while (true) {
        if (level == n) {
          pending.push_back(make_action(schema, binding, fluents, effect));
          if (level == 0) break;
          --level;
          continue;
        }
        const int param = order[level];
        const std::vector<int>& candidates = *domains[param];
        bool bound = false;
        while (at[level] < candidates.size()) {
          binding[param] = candidates[at[level]++];
          const auto& c = checks[level + 1];
          if (std::all_of(c.begin(), c.end(), [&](const Lit* l) { return holds(*l, binding); })) {
            bound = true;
            break;
          }
        }
        if (bound) {
          ++level;
          if (level < n) at[level] = 0;
          continue;
        }
        binding[param] = -1;
        if (level == 0) break;
        --level;
      }
    }
    add_actions(std::move(pending));
  }

  // Parameters with the most static constraints on the already-ordered ones first, so pruning starts early.
  std::vector<int> parameter_order(const Conj& disjunct, size_t n) const {
    std::vector<int> order;
    std::vector<bool> placed(n, false);
    for (size_t step = 0; step < n; ++step) {
      int best = -1, best_score = -1;
      for (size_t p = 0; p < n; ++p) {
        if (placed[p]) continue;
        int score = 0;
        for (const Lit& l : disjunct) {
          if (l.predicate != kEquality && !is_static_[l.predicate]) continue;
          bool mentions = false, rest_placed = true;
          for (int t : l.terms) {
            if (!is_param(t)) continue;
            if (param_of(t) == int(p)) mentions = true;
            else if (!placed[param_of(t)]) rest_placed = false;
          }
          if (mentions && rest_placed) score += 2 + (l.positive ? 1 : 0);
        }
        if (score > best_score) best = int(p), best_score = score;
      }
      placed[best] = true;
      order.push_back(best);
    }
    return order;
  }

  std::vector<int> bind(const std::vector<int>& terms, const std::vector<int>& binding) const {
    std::vector<int> objects(terms.size());
    for (size_t k = 0; k < terms.size(); ++k) objects[k] = is_param(terms[k]) ? binding[param_of(terms[k])] : terms[k];
    return objects;
  }

  bool holds(const Lit& l, const std::vector<int>& binding) const {
    const std::vector<int> objects = bind(l.terms, binding);
    const bool value = l.predicate == kEquality ? objects[0] == objects[1]
                                                : static_facts_.count(key_of(l.predicate, objects)) > 0;
    return value == l.positive;
  }

  struct Pending {
    const ActionSchema* schema;
    std::vector<int> binding;
    std::vector<Fact> pre_true, pre_false, add, del;
    bool contradictory = false;
  };

  Pending make_action(const ActionSchema& schema, const std::vector<int>& binding, const std::vector<const Lit*>& fluents,
                      const std::vector<Lit>& effect) {
    Pending a{&schema, binding, {}, {}, {}, {}, false};
    for (const Lit* l : fluents) (l->positive ? a.pre_true : a.pre_false).push_back(intern(l->predicate, bind(l->terms, binding)));
    for (const Lit& l : effect) (l.positive ? a.add : a.del).push_back(intern(l.predicate, bind(l.terms, binding)));
    for (auto* v : {&a.pre_true, &a.pre_false, &a.add, &a.del}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    std::vector<Fact> both;
    std::set_intersection(a.pre_true.begin(), a.pre_true.end(), a.pre_false.begin(), a.pre_false.end(),
                          std::back_inserter(both));
    a.contradictory = !both.empty();
    // PDDL applies deletes before adds: an atom both deleted and added ends up true.
    std::vector<Fact> del;
    std::set_difference(a.del.begin(), a.del.end(), a.add.begin(), a.add.end(), std::back_inserter(del));
    a.del = std::move(del);
    return a;
  }

  // Keeps, per binding, only the disjuncts no other disjunct of it makes redundant (same effect, weaker precondition).
  void add_actions(std::vector<Pending> pending) {
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Pending& a, const Pending& b) { return a.binding < b.binding; });
    for (size_t from = 0; from < pending.size();) {
      size_t to = from;
      while (to < pending.size() && pending[to].binding == pending[from].binding) ++to;
      std::vector<char> keep(to - from, 0);
      for (size_t i = from; i < to; ++i) {
        const Pending& a = pending[i];
        if (a.contradictory) continue;
        bool redundant = false;
        for (size_t j = from; j < to && !redundant; ++j) {
          const Pending& b = pending[j];
          if (j == i || b.contradictory) continue;
          const bool weaker = std::includes(a.pre_true.begin(), a.pre_true.end(), b.pre_true.begin(), b.pre_true.end()) &&
                              std::includes(a.pre_false.begin(), a.pre_false.end(), b.pre_false.begin(), b.pre_false.end());
          const bool same = a.pre_true == b.pre_true && a.pre_false == b.pre_false;
          redundant = weaker && (!same || j < i);
        }
        keep[i - from] = !redundant;
      }
      for (size_t i = from; i < to; ++i) {
        if (!keep[i - from]) continue;
        if (actions_.size() >= max_actions_)
          throw std::runtime_error("grounding " + domain_.name + "/" + problem_.name + ": more than " +
                                   std::to_string(max_actions_) + " ground actions");
        actions_.push_back(std::move(pending[i]));
      }
      from = to;
    }
  }

  // ---- relaxed reachability ----
  void explore_and_compact() {
    const size_t fact_count = fact_atoms_.size();
    std::vector<std::vector<int>> users(fact_count);
    std::vector<int> missing(actions_.size());
    std::vector<char> reached(fact_count, 0), usable(actions_.size(), 0);
    std::vector<Fact> queue;
    for (size_t a = 0; a < actions_.size(); ++a) {
      missing[a] = int(actions_[a].pre_true.size());
      for (Fact f : actions_[a].pre_true) users[f].push_back(int(a));
    }
    auto reach = [&](Fact f) {
      if (!reached[f]) reached[f] = 1, queue.push_back(f);
    };
    auto fire = [&](size_t a) {
      usable[a] = 1;
      for (Fact f : actions_[a].add) reach(f);
    };
    for (Fact f : init_facts_) reach(f);
    for (size_t a = 0; a < actions_.size(); ++a)
      if (missing[a] == 0) fire(a);
    for (size_t next = 0; next < queue.size(); ++next)
      for (int a : users[queue[next]])
        if (--missing[a] == 0) fire(size_t(a));

    std::vector<Fact> renumber(fact_count, -1);
    for (size_t f = 0; f < fact_count; ++f) {
      if (!reached[f]) continue;
      renumber[f] = Fact(task_.facts.size());
      task_.facts.push_back(fact_atoms_[f]);
    }
    auto keep = [&](const std::vector<Fact>& facts) {
      std::vector<Fact> out;
      for (Fact f : facts)
        if (renumber[f] >= 0) out.push_back(renumber[f]);
      return out;
    };
    for (size_t a = 0; a < actions_.size(); ++a) {
      if (!usable[a]) continue;
      Pending& p = actions_[a];
      GroundAction g;
      g.name = p.schema->name;
      for (int o : p.binding) g.args.push_back(universe_.objects()[o].name);
      g.pre_true = keep(p.pre_true);
      g.pre_false = keep(p.pre_false);  // a never-true atom's negation always holds
      g.add = keep(p.add);
      g.del = keep(p.del);
      task_.actions.push_back(std::move(g));
    }
    std::vector<Fact> init;
    for (Fact f : init_facts_) init.push_back(renumber[f]);
    std::sort(init.begin(), init.end());
    init.erase(std::unique(init.begin(), init.end()), init.end());
    task_.init = std::move(init);
    renumber_ = std::move(renumber);
  }

  void ground_goal() {
    std::unordered_map<std::string, int> env;
    const Dnf dnf = to_dnf(problem_.goal, false, env, "goal of " + problem_.name);
    std::vector<GoalConjunct> conjuncts;
    for (const Conj& c : dnf) {
      GoalConjunct g;
      bool possible = true;
      for (const Lit& l : c) {
        // Only fluent literals remain: static and equality ones over objects were decided in to_dnf.
        const auto it = fact_index_.find(key_of(l.predicate, l.terms));
        const Fact f = it == fact_index_.end() ? -1 : renumber_[it->second];
        if (l.positive) {
          if (f < 0) possible = false;  // never true, even in the relaxation
          else g.must_true.push_back(f);
        } else if (f >= 0) {
          g.must_false.push_back(f);
        }
      }
      if (!possible) continue;
      std::sort(g.must_true.begin(), g.must_true.end());
      std::sort(g.must_false.begin(), g.must_false.end());
      conjuncts.push_back(std::move(g));
    }
    // A conjunct implied by another is redundant: the weaker one is reached no later.
    for (size_t i = 0; i < conjuncts.size(); ++i) {
      const GoalConjunct& a = conjuncts[i];
      bool redundant = false;
      for (size_t j = 0; j < conjuncts.size() && !redundant; ++j) {
        if (j == i) continue;
        const GoalConjunct& b = conjuncts[j];
        const bool weaker = std::includes(a.must_true.begin(), a.must_true.end(), b.must_true.begin(), b.must_true.end()) &&
                            std::includes(a.must_false.begin(), a.must_false.end(), b.must_false.begin(), b.must_false.end());
        const bool same = a.must_true == b.must_true && a.must_false == b.must_false;
        redundant = weaker && (!same || j < i);
      }
      if (!redundant) task_.goal.push_back(a);
    }
  }

  const Domain& domain_;
  const Problem& problem_;
  ObjectUniverse universe_;
  size_t max_actions_;
  std::unordered_map<std::string, int> predicate_index_;
  std::vector<bool> is_static_;
  std::unordered_set<std::string> static_facts_;
  std::unordered_map<std::string, Fact> fact_index_;  // provisional numbering, before reachability
  std::vector<Atom> fact_atoms_;
  std::vector<Fact> init_facts_;
  std::vector<Pending> actions_;
  std::vector<Fact> renumber_;
  GroundTask task_;
};

}  // namespace

GroundTask ground(const Domain& domain, const Problem& problem, size_t max_actions) {
  return Grounder(domain, problem, max_actions).run();
}

}  // namespace affctx::pddl
