// Builds Domain and Problem from the s-expressions of their texts, checking every name against its declaration
// so that a mistake is reported where it is written rather than as a silently unreachable action later.
#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "pddl/pddl.h"
#include "pddl/sexpr.h"
#include "pddl/types.h"

namespace affctx::pddl {

ParseError::ParseError(const std::string& source, int line, int column, const std::string& message)
    : std::runtime_error(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      source(source),
      line(line),
      column(column) {}

std::string Atom::text() const {
  std::string out = "(" + predicate;
  for (const std::string& a : args) out += " " + a;
  return out + ")";
}

bool Atom::operator<(const Atom& other) const {
  if (predicate != other.predicate) return predicate < other.predicate;
  return args < other.args;
}

namespace {

// Requirements whose constructs the subset has (or, like :adl, that only name constructs checked where used).
const std::set<std::string> kSupportedRequirements = {
    "strips", "typing", "negative-preconditions", "equality", "disjunctive-preconditions",
    "existential-preconditions", "universal-preconditions", "quantified-preconditions", "adl"};

// Keywords of PDDL features outside the subset, so that their use reads as "unsupported", not as a typo.
const std::map<std::string, std::string> kUnsupportedHeads = {
    {"when", "conditional effects ('when')"},
    {"either", "'either' types"},
    {"increase", "numeric effects ('increase')"},
    {"decrease", "numeric effects ('decrease')"},
    {"assign", "numeric effects ('assign')"},
    {"scale-up", "numeric effects ('scale-up')"},
    {"scale-down", "numeric effects ('scale-down')"},
    {"<", "numeric comparisons"},
    {">", "numeric comparisons"},
    {"<=", "numeric comparisons"},
    {">=", "numeric comparisons"},
    {"preference", "preferences"},
    {"at", "timed literals ('at')"},
    {"over", "durative conditions ('over')"},
    {"sometime", "trajectory constraints"},
    {"always", "trajectory constraints"},
};

const std::set<std::string> kReserved = {"and", "or", "not", "imply", "exists", "forall", "=", "when", "either",
                                         "define", "-"};

bool is_variable(const std::string& name) { return !name.empty() && name[0] == '?'; }

class Builder {
 public:
  explicit Builder(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const Sexpr& at, const std::string& message) const {
    throw ParseError(source_, at.line, at.column, message);
  }

  const Sexpr& list(const Sexpr& e, const std::string& what) const {
    if (!e.is_list) fail(e, "expected " + what + ", got '" + e.atom + "'");
    return e;
  }

  // A name: an atom that is neither a variable, a keyword (":...") nor the typed-list dash.
  std::string name(const Sexpr& e, const std::string& what) const {
    if (e.is_list) fail(e, "expected " + what + ", got a list");
    if (e.atom.empty() || is_variable(e.atom) || e.atom[0] == ':' || e.atom == "-")
      fail(e, "expected " + what + ", got '" + e.atom + "'");
    return e.atom;
  }

  std::string variable(const Sexpr& e) const {
    if (e.is_list || !is_variable(e.atom) || e.atom.size() < 2)
      fail(e, "expected a variable (?name), got " + (e.is_list ? std::string("a list") : "'" + e.atom + "'"));
    return e.atom;
  }

  void check_type(const Sexpr& at, const std::string& type, const TypeHierarchy& types) const {
    if (!types.declared(type)) fail(at, "unknown type '" + type + "'");
  }

  // "a b - t c - u d": names (or ?variables) from items[from..], each typed by the type after its dash, `object`
  // when none follows. `either` is outside the subset.
  std::vector<TypedName> typed_list(const Sexpr& l, size_t from, bool variables, const TypeHierarchy* types) const {
    std::vector<TypedName> out;
    size_t untyped_from = 0;
    for (size_t k = from; k < l.items.size(); ++k) {
      const Sexpr& item = l.items[k];
      if (!item.is_list && item.atom == "-") {
        if (k + 1 >= l.items.size()) fail(item, "'-' with no type after it");
        const Sexpr& type_expr = l.items[k + 1];
        if (type_expr.is_list) {
          if (!type_expr.items.empty() && !type_expr.items[0].is_list && type_expr.items[0].atom == "either")
            fail(type_expr, "'either' types are outside the supported PDDL subset");
          fail(type_expr, "expected a type name after '-'");
        }
        if (untyped_from == out.size()) fail(item, "'-' with no names before it");
        const std::string type = name(type_expr, "a type name");
        if (types) check_type(type_expr, type, *types);
        for (size_t n = untyped_from; n < out.size(); ++n) out[n].type = type;
        untyped_from = out.size();
        ++k;
        continue;
      }
      TypedName t;
      t.name = variables ? variable(item) : name(item, "a name");
      out.push_back(t);
    }
    return out;
  }

  // Requirements: as written without ':'; one the subset lacks is an error here rather than a puzzling one later.
  std::vector<std::string> requirements(const Sexpr& section) const {
    std::vector<std::string> out;
    for (size_t k = 1; k < section.items.size(); ++k) {
      const Sexpr& r = section.items[k];
      if (r.is_list || r.atom.size() < 2 || r.atom[0] != ':') fail(r, "expected a requirement such as :strips");
      const std::string req = r.atom.substr(1);
      if (!kSupportedRequirements.count(req))
        fail(r, "requirement :" + req + " is outside the supported PDDL subset");
      out.push_back(req);
    }
    return out;
  }

 protected:
  std::string source_;
};

struct Signature {
  std::vector<TypedName> parameters;
};

// Names a formula may use: the predicates, the objects terms may name, and the variables in scope.
struct Context {
  const std::unordered_map<std::string, Signature>* predicates = nullptr;
  const std::unordered_set<std::string>* objects = nullptr;
  const TypeHierarchy* types = nullptr;
  std::vector<std::string> scope;  // innermost last
};

class FormulaBuilder : public Builder {
 public:
  using Builder::Builder;

  std::string term(const Sexpr& e, const Context& ctx) const {
    if (e.is_list) fail(e, "function terms are outside the supported PDDL subset");
    if (is_variable(e.atom)) {
      if (std::find(ctx.scope.begin(), ctx.scope.end(), e.atom) == ctx.scope.end())
        fail(e, "undeclared variable '" + e.atom + "'");
      return e.atom;
    }
    const std::string n = name(e, "a term (object or ?variable)");
    if (!ctx.objects->count(n)) fail(e, "unknown object or constant '" + n + "'");
    return n;
  }

  [[noreturn]] void unsupported_or_undeclared(const Sexpr& head) const {
    const auto u = kUnsupportedHeads.find(head.atom);
    if (u != kUnsupportedHeads.end()) fail(head, u->second + " are outside the supported PDDL subset");
    fail(head, "undeclared predicate '" + head.atom + "'");
  }

  Atom atom(const Sexpr& e, const Context& ctx) const {
    list(e, "an atom (predicate args...)");
    if (e.items.empty()) fail(e, "expected an atom, got ()");
    const Sexpr& head = e.items[0];
    if (head.is_list) fail(head, "expected a predicate name, got a list");
    const auto p = ctx.predicates->find(head.atom);
    if (p == ctx.predicates->end()) unsupported_or_undeclared(head);
    Atom a;
    a.predicate = head.atom;
    for (size_t k = 1; k < e.items.size(); ++k) a.args.push_back(term(e.items[k], ctx));
    if (a.args.size() != p->second.parameters.size())
      fail(e, "predicate '" + a.predicate + "' takes " + std::to_string(p->second.parameters.size()) +
                  " argument(s), got " + std::to_string(a.args.size()));
    return a;
  }

  // Formula depth is bounded by the reader's nesting limit, so recursion here is safe.
  Formula formula(const Sexpr& e, Context& ctx) const {
    list(e, "a formula");
    Formula f;
    if (e.items.empty()) return f;  // "()" is the empty precondition
    const Sexpr& head = e.items[0];
    if (head.is_list) fail(head, "expected a connective or predicate name, got a list");
    const std::string& op = head.atom;
    const size_t args = e.items.size() - 1;
    auto children = [&](size_t from) {
      for (size_t k = from; k < e.items.size(); ++k) f.children.push_back(formula(e.items[k], ctx));
    };
    if (op == "and" || op == "or") {
      f.kind = op == "and" ? Formula::Kind::kAnd : Formula::Kind::kOr;
      children(1);
    } else if (op == "not") {
      if (args != 1) fail(e, "'not' takes one formula, got " + std::to_string(args));
      f.kind = Formula::Kind::kNot;
      children(1);
    } else if (op == "imply") {
      if (args != 2) fail(e, "'imply' takes two formulas, got " + std::to_string(args));
      f.kind = Formula::Kind::kImply;
      children(1);
    } else if (op == "exists" || op == "forall") {
      if (args != 2) fail(e, "'" + op + "' takes a variable list and a formula");
      f.kind = op == "exists" ? Formula::Kind::kExists : Formula::Kind::kForall;
      f.variables = typed_list(list(e.items[1], "a variable list"), 0, true, ctx.types);
      const size_t scope_size = ctx.scope.size();
      for (const TypedName& v : f.variables) ctx.scope.push_back(v.name);
      f.children.push_back(formula(e.items[2], ctx));
      ctx.scope.resize(scope_size);
    } else if (op == "=") {
      if (args != 2) fail(e, "'=' takes two terms, got " + std::to_string(args));
      f.kind = Formula::Kind::kEquals;
      f.atom.predicate = "=";
      f.atom.args = {term(e.items[1], ctx), term(e.items[2], ctx)};
    } else {
      f.kind = Formula::Kind::kAtom;
      f.atom = atom(e, ctx);
    }
    return f;
  }

  // A conjunction of literals; anything else an effect can be in full PDDL is outside the subset.
  std::vector<Literal> effect(const Sexpr& e, const Context& ctx) const {
    std::vector<Literal> out;
    list(e, "an effect");
    if (e.items.empty()) return out;
    const Sexpr& head = e.items[0];
    if (!head.is_list && head.atom == "and") {
      for (size_t k = 1; k < e.items.size(); ++k) {
        for (Literal& l : effect(list(e.items[k], "an effect literal"), ctx)) out.push_back(std::move(l));
      }
      return out;
    }
    if (!head.is_list && head.atom == "forall")
      fail(head, "universal effects ('forall' in an effect) are outside the supported PDDL subset");
    if (!head.is_list && (head.atom == "or" || head.atom == "exists" || head.atom == "imply" || head.atom == "="))
      fail(head, "'" + head.atom + "' cannot appear in an effect");
    Literal l;
    if (!head.is_list && head.atom == "not") {
      if (e.items.size() != 2) fail(e, "'not' takes one atom");
      l.positive = false;
      l.atom = atom(e.items[1], ctx);
    } else {
      l.atom = atom(e, ctx);
    }
    out.push_back(std::move(l));
    return out;
  }
};

// The sections of a (define ...) after its header, each by keyword; a repeated section is an error.
std::vector<std::pair<std::string, const Sexpr*>> sections(const Builder& b, const Sexpr& define, size_t from) {
  std::vector<std::pair<std::string, const Sexpr*>> out;
  std::set<std::string> seen;
  for (size_t k = from; k < define.items.size(); ++k) {
    const Sexpr& s = b.list(define.items[k], "a section such as (:predicates ...)");
    if (s.items.empty() || s.items[0].is_list || s.items[0].atom.empty() || s.items[0].atom[0] != ':')
      b.fail(s, "expected a section starting with a keyword such as :predicates");
    const std::string key = s.items[0].atom;
    if (key != ":action" && !seen.insert(key).second) b.fail(s, "section " + key + " appears twice");
    out.emplace_back(key, &s);
  }
  return out;
}

std::string header_name(const Builder& b, const Sexpr& root, const std::string& kind) {
  b.list(root, "(define (" + kind + " name) ...)");
  if (root.items.size() < 2 || root.items[0].is_list || root.items[0].atom != "define")
    b.fail(root, "expected (define (" + kind + " name) ...)");
  const Sexpr& h = b.list(root.items[1], "(" + kind + " name)");
  if (h.items.size() != 2 || h.items[0].is_list || h.items[0].atom != kind)
    b.fail(h, "expected (" + kind + " name)");
  return b.name(h.items[1], "a " + kind + " name");
}

// A domain section outside the subset is named as unsupported where it is written; an unknown one as unknown.
void reject_unknown_domain_sections(const Builder& b,
                                    const std::vector<std::pair<std::string, const Sexpr*>>& parts) {
  for (const auto& [key, s] : parts) {
    static const std::set<std::string> kKnown = {":requirements", ":types", ":constants", ":predicates",
                                                 ":action"};
    if (kKnown.count(key)) continue;
    if (key == ":functions") b.fail(*s, "numeric fluents (:functions) are outside the supported PDDL subset");
    if (key == ":durative-action") b.fail(*s, "durative actions are outside the supported PDDL subset");
    if (key == ":derived") b.fail(*s, "derived predicates (:derived) are outside the supported PDDL subset");
    if (key == ":constraints") b.fail(*s, "constraints are outside the supported PDDL subset");
    b.fail(*s, "unknown or unsupported domain section " + key);
  }
}

// The (:types ...) section: each declared type and its parent, in the order first named. A parent named only
// after a dash is declared implicitly (under object), as planners commonly allow; declaring it explicitly later
// may still give it a parent of its own.
std::vector<TypedName> declared_types(const Builder& b, const Sexpr& section) {
  std::map<std::string, std::string> parent;
  std::set<std::string> implicit;
  std::vector<std::string> order;
  for (const TypedName& t : b.typed_list(section, 1, false, nullptr)) {
    auto declare = [&](const std::string& type, const std::string& up, bool is_implicit) {
      if (type == "object") return;
      const auto it = parent.find(type);
      if (it == parent.end()) {
        parent[type] = up;
        order.push_back(type);
        if (is_implicit) implicit.insert(type);
      } else if (!is_implicit) {
        if (implicit.erase(type)) {
          it->second = up;
        } else if (it->second != up) {
          b.fail(section, "type '" + type + "' declared with two parents ('" + it->second + "' and '" + up + "')");
        }
      }
    };
    if (t.name == "object" && t.type != "object") b.fail(section, "type 'object' is the root and has no parent");
    declare(t.type, "object", true);
    declare(t.name, t.type, false);
  }
  for (const std::string& type : order) {  // a cycle would make every walk up the hierarchy endless
    std::string t = type;
    for (size_t steps = 0; t != "object"; ++steps) {
      if (steps > parent.size()) b.fail(section, "the type hierarchy has a cycle through '" + type + "'");
      t = parent.at(t);
    }
  }
  std::vector<TypedName> types;
  for (const std::string& type : order) types.push_back({type, parent.at(type)});
  return types;
}

// The (:predicates ...) section: each declaration in order; `signatures` gets each by name, for the formulas.
std::vector<PredicateSignature> declared_predicates(const Builder& b, const Sexpr& section, const TypeHierarchy& types,
                                                    std::unordered_map<std::string, Signature>& signatures) {
  std::vector<PredicateSignature> out;
  for (size_t k = 1; k < section.items.size(); ++k) {
    const Sexpr& p = b.list(section.items[k], "a predicate declaration (name ?x - type ...)");
    if (p.items.empty()) b.fail(p, "empty predicate declaration");
    PredicateSignature sig;
    sig.name = b.name(p.items[0], "a predicate name");
    if (kReserved.count(sig.name)) b.fail(p.items[0], "'" + sig.name + "' is reserved and cannot name a predicate");
    sig.parameters = b.typed_list(p, 1, true, &types);
    if (!signatures.emplace(sig.name, Signature{sig.parameters}).second)
      b.fail(p, "predicate '" + sig.name + "' declared twice");
    out.push_back(std::move(sig));
  }
  return out;
}

// One (:action name :parameters (...) :precondition ... :effect ...) section; its formulas may name the
// predicates, the domain's constants and the action's parameters. `action_names`: those before it, so that a
// repeated name is reported before anything in the action's body.
ActionSchema action_schema(const FormulaBuilder& b, const Sexpr& section,
                           const std::unordered_map<std::string, Signature>& predicates,
                           const std::unordered_set<std::string>& constant_names, const TypeHierarchy& types,
                           std::set<std::string>& action_names) {
  if (section.items.size() < 2) b.fail(section, "an action needs a name");
  ActionSchema a;
  a.name = b.name(section.items[1], "an action name");
  if (!action_names.insert(a.name).second) b.fail(section.items[1], "action '" + a.name + "' declared twice");
  const Sexpr* precondition = nullptr;
  const Sexpr* effect = nullptr;
  std::set<std::string> keys;
  for (size_t k = 2; k < section.items.size(); k += 2) {
    const Sexpr& key_expr = section.items[k];
    if (key_expr.is_list || key_expr.atom.empty() || key_expr.atom[0] != ':')
      b.fail(key_expr, "expected :parameters, :precondition or :effect");
    if (!keys.insert(key_expr.atom).second) b.fail(key_expr, key_expr.atom + " appears twice");
    if (k + 1 >= section.items.size()) b.fail(key_expr, key_expr.atom + " has no value");
    const Sexpr& value = section.items[k + 1];
    if (key_expr.atom == ":parameters") {
      a.parameters = b.typed_list(b.list(value, "a parameter list"), 0, true, &types);
      std::set<std::string> unique;
      for (const TypedName& p : a.parameters)
        if (!unique.insert(p.name).second) b.fail(value, "parameter " + p.name + " declared twice");
    } else if (key_expr.atom == ":precondition") {
      precondition = &value;
    } else if (key_expr.atom == ":effect") {
      effect = &value;
    } else {
      b.fail(key_expr, "unsupported action key " + key_expr.atom);
    }
  }
  Context ctx{&predicates, &constant_names, &types, {}};
  for (const TypedName& p : a.parameters) ctx.scope.push_back(p.name);
  if (precondition) a.precondition = b.formula(*precondition, ctx);
  if (effect) a.effect = b.effect(*effect, ctx);
  return a;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read PDDL file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Domain parse_domain(const std::string& text, const std::string& source) {
  const Sexpr root = read_sexpr(text, source);
  FormulaBuilder b(source);
  Domain d;
  d.name = header_name(b, root, "domain");
  const auto parts = sections(b, root, 2);
  auto section = [&](const std::string& key) -> const Sexpr* {
    for (const auto& [k, s] : parts)
      if (k == key) return s;
    return nullptr;
  };
  reject_unknown_domain_sections(b, parts);
  if (const Sexpr* s = section(":requirements")) d.requirements = b.requirements(*s);
  if (const Sexpr* s = section(":types")) d.types = declared_types(b, *s);
  const TypeHierarchy types(d.types);

  std::unordered_set<std::string> constant_names;
  if (const Sexpr* s = section(":constants")) {
    d.constants = b.typed_list(*s, 1, false, &types);
    for (size_t k = 0; k < d.constants.size(); ++k)
      if (!constant_names.insert(d.constants[k].name).second)
        b.fail(*s, "constant '" + d.constants[k].name + "' declared twice");
  }

  std::unordered_map<std::string, Signature> predicates;
  if (const Sexpr* s = section(":predicates")) d.predicates = declared_predicates(b, *s, types, predicates);

  std::set<std::string> action_names;
  for (const auto& [key, s] : parts) {
    if (key != ":action") continue;
    d.actions.push_back(action_schema(b, *s, predicates, constant_names, types, action_names));
  }
  return d;
}

Problem parse_problem(const std::string& text, const Domain& domain, const std::string& source) {
  const Sexpr root = read_sexpr(text, source);
  FormulaBuilder b(source);
  Problem p;
  p.name = header_name(b, root, "problem");
  const auto parts = sections(b, root, 2);
  const TypeHierarchy types(domain.types);
  std::unordered_map<std::string, Signature> predicates;
  for (const PredicateSignature& sig : domain.predicates) predicates[sig.name] = Signature{sig.parameters};
  std::unordered_map<std::string, std::string> object_type;
  std::unordered_set<std::string> object_names;
  for (const TypedName& c : domain.constants) {
    object_type[c.name] = c.type;
    object_names.insert(c.name);
  }
  const Sexpr* goal = nullptr;
  bool have_domain = false;
  for (const auto& [key, s] : parts) {
    if (key == ":domain") {
      if (s->items.size() != 2) b.fail(*s, "expected (:domain name)");
      p.domain_name = b.name(s->items[1], "a domain name");
      if (p.domain_name != domain.name)
        b.fail(s->items[1], "problem is for domain '" + p.domain_name + "', not '" + domain.name + "'");
      have_domain = true;
    } else if (key == ":requirements") {
      b.requirements(*s);
    } else if (key == ":objects") {
      for (const TypedName& o : b.typed_list(*s, 1, false, &types)) {
        const auto known = object_type.find(o.name);
        if (known != object_type.end()) {
          // Repeating a domain constant with its own type is harmless; anything else is a clash.
          const bool is_constant = std::any_of(domain.constants.begin(), domain.constants.end(),
                                               [&](const TypedName& c) { return c.name == o.name; });
          if (!is_constant || known->second != o.type) b.fail(*s, "object '" + o.name + "' declared twice");
          continue;
        }
        object_type[o.name] = o.type;
        object_names.insert(o.name);
        p.objects.push_back(o);
      }
    } else if (key == ":init") {
      // Parsed after :objects below, whatever the order in the file.
    } else if (key == ":goal") {
      if (s->items.size() != 2) b.fail(*s, "expected (:goal formula)");
      goal = &s->items[1];
    } else if (key == ":metric") {
      b.fail(*s, "metrics (:metric) are outside the supported PDDL subset (every action costs 1)");
    } else if (key == ":constraints") {
      b.fail(*s, "constraints are outside the supported PDDL subset");
    } else {
      b.fail(*s, "unknown or unsupported problem section " + key);
    }
  }
  if (!have_domain) b.fail(root, "problem has no (:domain name)");
  if (!goal) b.fail(root, "problem has no (:goal ...)");
  Context ctx{&predicates, &object_names, &types, {}};
  std::set<Atom> init;
  for (const auto& [key, s] : parts) {
    if (key != ":init") continue;
    for (size_t k = 1; k < s->items.size(); ++k) {
      const Sexpr& fact = b.list(s->items[k], "an initial atom");
      if (!fact.items.empty() && !fact.items[0].is_list) {
        const std::string& head = fact.items[0].atom;
        if (head == "=") b.fail(fact, "numeric fluents ('=' in :init) are outside the supported PDDL subset");
        if (head == "not") b.fail(fact, "negative initial atoms: :init lists the true atoms (closed world)");
      }
      const Atom a = b.atom(fact, ctx);
      if (init.insert(a).second) p.init.push_back(a);
    }
  }
  p.goal = b.formula(*goal, ctx);
  return p;
}

Domain read_domain(const std::filesystem::path& path) { return parse_domain(read_text(path), path.string()); }

Problem read_problem(const std::filesystem::path& path, const Domain& domain) {
  return parse_problem(read_text(path), domain, path.string());
}

}  // namespace affctx::pddl
