// Plan validation on the un-grounded domain and problem, independent of the grounder and the search, so that it
// can check their output as well as any other planner's.
#include <set>
#include <unordered_map>

#include "pddl/pddl.h"
#include "pddl/types.h"

namespace affctx::pddl {

namespace {

using Env = std::unordered_map<std::string, std::string>;  // ?variable -> object

class Replay {
 public:
  Replay(const Domain& domain, const Problem& problem) : universe_(domain, &problem) {
    state_.insert(problem.init.begin(), problem.init.end());
  }

  std::set<Atom>& state() { return state_; }
  const ObjectUniverse& universe() const { return universe_; }

  Atom bind(const Atom& a, const Env& env) const {
    Atom out{a.predicate, {}};
    for (const std::string& arg : a.args) {
      const auto it = env.find(arg);
      out.args.push_back(it == env.end() ? arg : it->second);
    }
    return out;
  }

  // Calls body for each tuple of objects the quantified variables range over, bound in env, until it returns
  // false; returns whether it never did. The variables' earlier bindings (shadowed ones) are restored.
  template <typename Body>
  bool for_each_binding(const Formula& f, Env& env, Body&& body) const {
    std::vector<const std::vector<int>*> domains;
    for (const TypedName& v : f.variables) domains.push_back(&universe_.objects_of(v.type));
    Env saved;
    for (const TypedName& v : f.variables)
      if (env.count(v.name)) saved[v.name] = env[v.name];
    std::vector<size_t> at(f.variables.size(), 0);
    bool all = true, empty = false;
    for (const auto* d : domains) empty = empty || d->empty();
    while (!empty) {
      for (size_t k = 0; k < f.variables.size(); ++k)
        env[f.variables[k].name] = universe_.objects()[(*domains[k])[at[k]]].name;
      if (!body()) {
        all = false;
        break;
      }
      size_t k = 0;
      while (k < at.size() && ++at[k] == domains[k]->size()) at[k++] = 0;
      if (k == at.size()) break;
    }
    for (const TypedName& v : f.variables) env.erase(v.name);
    for (auto& [name, value] : saved) env[name] = value;
    return all;
  }

  // Formula depth is bounded by the reader, so this recursion is safe.
  bool holds(const Formula& f, Env& env) const {
    using K = Formula::Kind;
    switch (f.kind) {
      case K::kTrue: return true;
      case K::kAtom: return state_.count(bind(f.atom, env)) > 0;
      case K::kEquals: {
        const Atom a = bind(f.atom, env);
        return a.args[0] == a.args[1];
      }
      case K::kNot: return !holds(f.children[0], env);
      case K::kAnd:
        for (const Formula& c : f.children)
          if (!holds(c, env)) return false;
        return true;
      case K::kOr:
        for (const Formula& c : f.children)
          if (holds(c, env)) return true;
        return false;
      case K::kImply: return !holds(f.children[0], env) || holds(f.children[1], env);
      case K::kForall: return for_each_binding(f, env, [&] { return holds(f.children[0], env); });
      case K::kExists: return !for_each_binding(f, env, [&] { return !holds(f.children[0], env); });
    }
    return false;
  }

  std::string text(const Formula& f, const Env& env) const {
    using K = Formula::Kind;
    auto list = [&](const std::string& op) {
      std::string out = "(" + op;
      for (const Formula& c : f.children) out += " " + text(c, env);
      return out + ")";
    };
    switch (f.kind) {
      case K::kTrue: return "(and)";
      case K::kAtom: return bind(f.atom, env).text();
      case K::kEquals: {
        const Atom a = bind(f.atom, env);
        return "(= " + a.args[0] + " " + a.args[1] + ")";
      }
      case K::kNot: return list("not");
      case K::kAnd: return list("and");
      case K::kOr: return list("or");
      case K::kImply: return list("imply");
      case K::kExists:
      case K::kForall: {
        std::string vars;
        for (const TypedName& v : f.variables) vars += (vars.empty() ? "" : " ") + v.name + " - " + v.type;
        Env inner = env;
        for (const TypedName& v : f.variables) inner.erase(v.name);
        return std::string("(") + (f.kind == K::kExists ? "exists" : "forall") + " (" + vars + ") " +
               text(f.children[0], inner) + ")";
      }
    }
    return "";
  }

  // The smallest part of a false formula that makes it false: the first false conjunct, or the failing
  // instance of a forall, down to an atom where possible.
  std::string why_false(const Formula& f, Env& env) const {
    using K = Formula::Kind;
    if (f.kind == K::kAnd) {
      for (const Formula& c : f.children)
        if (!holds(c, env)) return why_false(c, env);
    }
    if (f.kind == K::kForall) {
      std::string why;
      for_each_binding(f, env, [&] {
        if (holds(f.children[0], env)) return true;
        why = why_false(f.children[0], env);
        return false;
      });
      if (!why.empty()) return why;
    }
    return text(f, env);
  }

 private:
  ObjectUniverse universe_;
  std::set<Atom> state_;
};

}  // namespace

Validation validate(const Domain& domain, const Problem& problem, const Plan& plan) {
  Validation v;
  Replay replay(domain, problem);
  auto finish = [&](int failed, const std::string& reason) {
    v.failed_step = failed;
    v.reason = reason;
    v.valid = reason.empty();
    v.final_state.assign(replay.state().begin(), replay.state().end());
    return v;
  };
  for (size_t k = 0; k < plan.steps.size(); ++k) {
    const PlanStep& step = plan.steps[k];
    const std::string where = "step " + std::to_string(k) + " " + step.text() + ": ";
    const ActionSchema* schema = nullptr;
    for (const ActionSchema& a : domain.actions)
      if (a.name == step.action) schema = &a;
    if (!schema) return finish(int(k), where + "unknown action '" + step.action + "'");
    if (step.args.size() != schema->parameters.size())
      return finish(int(k), where + "'" + schema->name + "' takes " + std::to_string(schema->parameters.size()) +
                                " argument(s), got " + std::to_string(step.args.size()));
    Env env;
    for (size_t p = 0; p < step.args.size(); ++p) {
      const TypedName& param = schema->parameters[p];
      const int object = replay.universe().index(step.args[p]);
      if (object < 0) return finish(int(k), where + "unknown object '" + step.args[p] + "'");
      const std::string& type = replay.universe().objects()[object].type;
      if (!replay.universe().types().is_a(type, param.type))
        return finish(int(k), where + "'" + step.args[p] + "' is of type " + type + ", not " + param.type +
                                  " (parameter " + param.name + ")");
      env[param.name] = step.args[p];
    }
    if (!replay.holds(schema->precondition, env))
      return finish(int(k), where + "precondition " + replay.why_false(schema->precondition, env) + " is false");
    // Deletes first, then adds: an atom both deleted and added stays true.
    std::vector<Atom> add, del;
    for (const Literal& l : schema->effect) (l.positive ? add : del).push_back(replay.bind(l.atom, env));
    for (const Atom& a : del) replay.state().erase(a);
    for (const Atom& a : add) replay.state().insert(a);
  }
  Env env;
  if (!replay.holds(problem.goal, env))
    return finish(-1, "goal not reached: " + replay.why_false(problem.goal, env) + " is false");
  return finish(-1, "");
}

}  // namespace affctx::pddl
