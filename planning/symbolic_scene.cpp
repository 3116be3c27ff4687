#include "planning/symbolic_scene.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "planning/affordance_domain_text.h"  // generated from planning/affordance.pddl by CMake

namespace affctx::arm {
namespace {

// The domain's spelling of an affordance: has-grasp ... has-wrap-grasp.
std::string affordance_predicate(int affordance_id) { return "has-" + affctx::affordance_names().at(affordance_id); }

bool is_variable(const std::string& word) { return !word.empty() && word[0] == '?'; }

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) {
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return std::tolower(c); });
    words.push_back(w);
  }
  return words;
}

// Clauses of the goal language: split at ',' and at the word "and".
std::vector<std::vector<std::string>> split_clauses(const std::string& goal) {
  std::vector<std::vector<std::string>> clauses;
  std::string part;
  std::istringstream in(goal);
  while (std::getline(in, part, ',')) {
    std::vector<std::string> clause;
    for (const std::string& w : split_words(part)) {
      if (w == "and") {
        if (!clause.empty()) clauses.push_back(std::move(clause));
        clause.clear();
      } else {
        clause.push_back(w);
      }
    }
    if (!clause.empty()) clauses.push_back(std::move(clause));
  }
  return clauses;
}

std::string join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

}  // namespace

std::string unique_name(const std::string& base, const std::set<std::string>& taken) {
  if (!taken.count(base)) return base;
  for (int k = 2;; ++k)
    if (!taken.count(base + "-" + std::to_string(k))) return base + "-" + std::to_string(k);
}

const std::string& affordance_domain_text() {
  static const std::string text = kAffordanceDomainText;
  return text;
}

const pddl::Domain& affordance_domain() {
  static const pddl::Domain domain = pddl::parse_domain(affordance_domain_text(), "affordance.pddl (built in)");
  return domain;
}

const SceneObject* SymbolicScene::find(const std::string& name) const {
  for (const auto& o : objects)
    if (o.name == name) return &o;
  return nullptr;
}

const SceneProp* SymbolicScene::find_prop(const std::string& name) const {
  for (const auto& p : props)
    if (p.name == name) return &p;
  return nullptr;
}

SymbolicScene scene_from_prediction(const train::Prediction& prediction, const std::vector<std::string>& categories,
                                    const std::vector<std::optional<Eigen::Vector3d>>& positions,
                                    const SceneOptions& options) {
  SymbolicScene scene;
  std::set<std::string> taken;
  for (size_t i = 0; i < prediction.objects.size(); ++i) {
    const train::PredictedObject& detected = prediction.objects[i];
    SceneObject o;
    o.detection = static_cast<int>(i);
    o.category = i < categories.size() ? categories[i] : "";
    o.name = unique_name(o.category.empty() ? "object-" + std::to_string(i + 1) : o.category, taken);
    taken.insert(o.name);
    for (int a = 0; a < kNumAffordances; ++a) o.affordances[a] = detected.pixels[a] >= options.min_pixels;
    if (i < positions.size()) o.position = positions[i];
    scene.objects.push_back(std::move(o));
  }
  return scene;
}

void add_prop(SymbolicScene& scene, const std::string& kind, const Eigen::Vector3d& position) {
  if (kind != "peg" && kind != "string" && kind != "beans")
    throw std::invalid_argument("a prop is a peg, a string or beans, not '" + kind + "'");
  std::set<std::string> taken;
  for (const auto& o : scene.objects) taken.insert(o.name);
  for (const auto& p : scene.props) taken.insert(p.name);
  scene.props.push_back({unique_name(kind, taken), kind, position});
}

std::vector<pddl::Atom> initial_state(const SymbolicScene& scene) {
  std::set<pddl::Atom> facts(scene.relations.begin(), scene.relations.end());
  std::set<std::string> placed, occupied;
  bool holding = false;
  for (const auto& r : scene.relations) {
    if ((r.predicate == "in" || r.predicate == "on") && r.args.size() == 2) {
      placed.insert(r.args[0]);
      occupied.insert(r.args[1]);
    } else if (r.predicate == "held" && r.args.size() == 1) {
      placed.insert(r.args[0]);
      holding = true;
    }
  }
  const auto& domain = affordance_domain();
  const auto declared = [&](const std::string& predicate) {
    return std::any_of(domain.predicates.begin(), domain.predicates.end(),
                       [&](const pddl::PredicateSignature& p) { return p.name == predicate; });
  };
  for (const auto& o : scene.objects) {
    for (int id = 1; id <= kNumAffordances; ++id)
      if (o.has(id)) facts.insert({affordance_predicate(id), {o.name}});
    // A class the domain does not know (another detector's) gives no class fact: the object is still usable by
    // its affordances and its name.
    if (!o.category.empty() && declared("is-" + o.category)) facts.insert({"is-" + o.category, {o.name}});
    if (!placed.count(o.name)) facts.insert({"on-table", {o.name}});
    if (!occupied.count(o.name)) facts.insert({"empty", {o.name}});
  }
  for (const auto& p : scene.props) facts.insert({"is-" + p.kind, {p.name}});
  if (!holding) facts.insert({"hand-empty", {}});
  return {facts.begin(), facts.end()};
}

std::string goal_to_pddl(const std::string& goal, const SymbolicScene& scene) {
  const auto first = goal.find_first_not_of(" \t\n");
  if (first == std::string::npos) throw std::invalid_argument("the goal is empty");
  if (goal[first] == '(') return goal.substr(first);

  std::vector<std::string> literals;
  std::set<std::string> variables;
  const auto object = [&](const std::string& word, const std::vector<std::string>& clause) {
    if (is_variable(word)) {
      variables.insert(word);
      return word;
    }
    if (!scene.find(word))
      throw std::invalid_argument("goal '" + join(clause) + "': no object '" + word + "' in the scene");
    return word;
  };
  const auto prop = [&](const std::string& kind, const std::string* word, const std::vector<std::string>& clause) {
    if (word) {
      const SceneProp* p = scene.find_prop(*word);
      if (!p || p->kind != kind)
        throw std::invalid_argument("goal '" + join(clause) + "': no " + kind + " named '" + *word + "'");
      return *word;
    }
    std::vector<std::string> of_kind;
    for (const auto& p : scene.props)
      if (p.kind == kind) of_kind.push_back(p.name);
    if (of_kind.size() != 1)
      throw std::invalid_argument("goal '" + join(clause) + "': " + std::to_string(of_kind.size()) + " " + kind +
                                  " props in the scene; name one");
    return of_kind.front();
  };
  const std::map<std::string, std::pair<std::string, std::string>> tool_verbs{
      {"pound", {"pounded", "peg"}}, {"cut", {"severed", "string"}}, {"scoop", {"scooped", "beans"}}};
  int anonymous = 0;
  for (const auto& clause : split_clauses(goal)) {
    const std::string& verb = clause[0];
    const size_t n = clause.size() - 1;
    const auto need = [&](size_t lo, size_t hi) {
      if (n < lo || n > hi)
        throw std::invalid_argument("goal '" + join(clause) + "': '" + verb + "' takes " +
                                    (lo == hi ? std::to_string(lo) : std::to_string(lo) + " or " + std::to_string(hi)) +
                                    " names");
    };
    if (verb == "in" || verb == "on") {
      need(2, 2);
      literals.push_back("(" + verb + " " + object(clause[1], clause) + " " + object(clause[2], clause) + ")");
    } else if (verb == "held" || verb == "on-table") {
      need(1, 1);
      literals.push_back("(" + verb + " " + object(clause[1], clause) + ")");
    } else if (tool_verbs.count(verb)) {
      need(0, 2);
      const auto& [predicate, kind] = tool_verbs.at(verb);
      // "pound hammer" names the tool when the word is an object, the prop when it is a prop.
      const std::string* prop_word = nullptr;
      const std::string* tool_word = nullptr;
      if (n == 2) prop_word = &clause[1], tool_word = &clause[2];
      if (n == 1) (scene.find_prop(clause[1]) ? prop_word : tool_word) = &clause[1];
      const std::string p = prop(kind, prop_word, clause);
      std::string tool;
      if (tool_word) {
        tool = object(*tool_word, clause);
      } else {
        tool = "?tool" + std::to_string(++anonymous);
        variables.insert(tool);
      }
      literals.push_back("(" + predicate + " " + p + " " + tool + ")");
    } else {
      throw std::invalid_argument("goal '" + join(clause) +
                                  "': unknown verb (in, on, held, on-table, pound, cut, scoop, or a PDDL goal)");
    }
  }
  if (literals.empty()) throw std::invalid_argument("the goal has no clause");
  std::string body = literals.size() == 1 ? literals[0] : "(and " + join(literals) + ")";
  if (variables.empty()) return body;
  std::string params;
  for (const auto& v : variables) params += (params.empty() ? "" : " ") + v + " - item";
  return "(exists (" + params + ") " + body + ")";
}

std::string problem_pddl(const SymbolicScene& scene, const std::string& goal_pddl, const std::string& problem_name) {
  std::ostringstream out;
  out << "(define (problem " << problem_name << ")\n  (:domain affordance)\n  (:objects";
  for (const auto& o : scene.objects) out << " " << o.name;
  if (!scene.objects.empty()) out << " - item";
  for (const auto& p : scene.props) out << " " << p.name;
  if (!scene.props.empty()) out << " - prop";
  out << ")\n  (:init";
  for (const auto& fact : initial_state(scene)) out << "\n    " << fact.text();
  out << ")\n  (:goal " << goal_pddl << "))\n";
  return out.str();
}

}  // namespace affctx::arm
