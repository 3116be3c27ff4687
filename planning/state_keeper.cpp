#include "planning/state_keeper.h"

#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/pose.h"

namespace affctx::arm {
namespace {

const std::set<std::string>& kept_predicates() {
  static const std::set<std::string> names{"in", "on", "held", "pounded", "severed", "scooped"};
  return names;
}

std::string vector_text(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}


// "(in spoon bowl)" -> atom; the kept state's own spelling, so a malformed one names the file.
pddl::Atom atom_from_text(const std::string& text, const std::string& where) {
  std::string inner = text;
  if (inner.size() < 2 || inner.front() != '(' || inner.back() != ')')
    throw std::runtime_error(where + ": '" + text + "' is not an atom \"(predicate arg ...)\"");
  std::istringstream in(inner.substr(1, inner.size() - 2));
  pddl::Atom atom;
  if (!(in >> atom.predicate)) throw std::runtime_error(where + ": '" + text + "' has no predicate");
  for (std::string w; in >> w;) atom.args.push_back(w);
  return atom;
}

bool relation_of(const pddl::Atom& r, const std::string& object) {
  return (r.predicate == "in" || r.predicate == "on" || r.predicate == "held") && !r.args.empty() &&
         r.args[0] == object;
}

// The object's in / on / held relations as text, "" when it has none (it stands on the table).
std::string relations_of(const std::vector<pddl::Atom>& relations, const std::string& object) {
  std::string s;
  for (const auto& r : relations)
    if (relation_of(r, object)) s += (s.empty() ? "" : " ") + r.text();
  return s;
}

}  // namespace

KeptState keep_state(const SymbolicScene& scene, const std::vector<pddl::Atom>& final_state,
                     const std::map<std::string, MovedObject>& moved) {
  KeptState kept;
  kept.props = scene.props;
  for (SceneObject o : scene.objects) {
    o.detection = -1;
    if (auto m = moved.find(o.name); m != moved.end()) {
      o.position = m->second.position;
      o.kept_grasp = m->second.release;
    }
    kept.objects.push_back(std::move(o));
  }
  for (const auto& fact : final_state)
    if (kept_predicates().count(fact.predicate)) kept.relations.push_back(fact);
  return kept;
}

void save_kept_state(const std::filesystem::path& file, const KeptState& state) {
  nlohmann::json j;
  j["format"] = "affctx-kept-state-1";
  j["objects"] = nlohmann::json::array();
  for (const auto& o : state.objects) {
    nlohmann::json e;
    e["name"] = o.name;
    e["class"] = o.category;
    e["affordances"] = nlohmann::json::array();
    for (int id = 1; id <= kNumAffordances; ++id)
      if (o.has(id)) e["affordances"].push_back(affctx::affordance_names()[id]);
    e["position"] = o.position ? vec3_to_json(*o.position) : nlohmann::json();
    e["grasp"] = o.kept_grasp ? pose_to_json(*o.kept_grasp) : nlohmann::json();
    j["objects"].push_back(e);
  }
  j["props"] = nlohmann::json::array();
  for (const auto& p : state.props) j["props"].push_back({{"name", p.name}, {"kind", p.kind}, {"position", vec3_to_json(p.position)}});
  j["relations"] = nlohmann::json::array();
  for (const auto& r : state.relations) j["relations"].push_back(r.text());
  write_file_atomically(file, j.dump(2) + "\n");
}

KeptState load_kept_state(const std::filesystem::path& file) {
  const nlohmann::json j = read_json_file(file, "the kept state");
  const std::string f = file.string();
  if (!json_format_is(j, "affctx-kept-state-1"))
    throw std::runtime_error(f + ": not a kept state (format \"affctx-kept-state-1\")");
  for (const char* key : {"objects", "props", "relations"})
    if (!j.contains(key) || !j[key].is_array()) throw std::runtime_error(f + ": \"" + key + "\" must be an array");
  KeptState state;
  try {
    for (size_t i = 0; i < j["objects"].size(); ++i) {
      const auto& e = j["objects"][i];
      const std::string where = f + ": objects[" + std::to_string(i) + "]";
      SceneObject o;
      o.name = e.at("name").get<std::string>();
      o.category = e.value("class", "");
      for (const auto& a : e.at("affordances")) o.affordances.at(affctx::affordance_id(a.get<std::string>()) - 1) = true;
      if (e.contains("position") && !e["position"].is_null()) o.position = vec3_from_json(e["position"], where + ".position");
      if (e.contains("grasp") && !e["grasp"].is_null()) o.kept_grasp = pose_from_json(e["grasp"]);
      state.objects.push_back(std::move(o));
    }
    for (size_t i = 0; i < j["props"].size(); ++i) {
      const auto& e = j["props"][i];
      const std::string where = f + ": props[" + std::to_string(i) + "]";
      state.props.push_back({e.at("name").get<std::string>(), e.at("kind").get<std::string>(),
                             vec3_from_json(e.at("position"), where + ".position")});
    }
    for (size_t i = 0; i < j["relations"].size(); ++i)
      state.relations.push_back(
          atom_from_text(j["relations"][i].get<std::string>(), f + ": relations[" + std::to_string(i) + "]"));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(f + ": malformed entry: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(f + ": " + e.what());
  }
  return state;
}

namespace {

// Horizontal: an object let go of over a container or a support falls into or onto it, which is not moving it.
double horizontal_distance(const SceneObject& a, const SceneObject& b) {
  return a.position && b.position ? (*a.position - *b.position).head<2>().norm()
                                  : std::numeric_limits<double>::infinity();
}

// Per kept object, the nearest unmatched seen one that may be it (index into `seen`), -1 when none.
std::vector<int> match_kept_objects(const std::vector<SceneObject>& seen, const KeptState& kept,
                                    const MergeOptions& options) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<int> match_of_kept(kept.objects.size(), -1);
  std::vector<bool> taken(seen.size(), false);
  for (size_t k = 0; k < kept.objects.size(); ++k) {
    const SceneObject& old = kept.objects[k];
    int best = -1;
    double best_distance = inf;
    for (size_t s = 0; s < seen.size(); ++s) {
      if (taken[s]) continue;
      const SceneObject& now = seen[s];
      const bool both_classed = !old.category.empty() && !now.category.empty();
      if (both_classed && old.category != now.category) continue;
      const double d = horizontal_distance(old, now);
      if (!both_classed && !(d < options.match_distance)) continue;
      if (best < 0 || d < best_distance) best = static_cast<int>(s), best_distance = d;
    }
    if (best >= 0) {
      match_of_kept[k] = best;
      taken[best] = true;
    }
  }
  return match_of_kept;
}

// Names: a matched object takes the kept name; a new one keeps its own unless a kept object has it.
void take_kept_names(MergeResult& result, const KeptState& kept, const std::vector<int>& match_of_kept) {
  SymbolicScene& scene = result.scene;
  std::set<std::string> names;
  for (const auto& o : kept.objects) names.insert(o.name);
  std::vector<bool> matched(scene.objects.size(), false);
  for (size_t k = 0; k < kept.objects.size(); ++k)
    if (match_of_kept[k] >= 0) {
      SceneObject& now = scene.objects[match_of_kept[k]];
      if (now.name != kept.objects[k].name)
        result.report.push_back("matched: detection '" + now.name + "' is the kept '" + kept.objects[k].name + "'");
      now.name = kept.objects[k].name;
      matched[match_of_kept[k]] = true;
    }
  for (size_t s = 0; s < scene.objects.size(); ++s) {
    if (matched[s]) continue;
    SceneObject& now = scene.objects[s];
    const std::string name = unique_name(now.name, names);
    if (name != now.name) result.report.push_back("new: '" + now.name + "' renamed '" + name + "' (a kept object has the name)");
    else result.report.push_back("new: '" + name + "' was not in the kept state");
    now.name = name;
    names.insert(name);
  }
}

// The kept objects: one not in view joins the scene with its last known place; a matched one keeps its kept place
// and grasp where it was seen there. Returns the names of those seen away from their kept place (with relations).
std::set<std::string> carry_kept_objects(MergeResult& result, const KeptState& kept,
                                         const std::vector<int>& match_of_kept, const MergeOptions& options) {
  const double inf = std::numeric_limits<double>::infinity();
  SymbolicScene& scene = result.scene;
  std::set<std::string> moved;
  for (size_t k = 0; k < kept.objects.size(); ++k) {
    const SceneObject& old = kept.objects[k];
    if (match_of_kept[k] < 0) {
      SceneObject keep = old;
      keep.detection = -1;
      scene.objects.push_back(keep);
      const std::string where = relations_of(kept.relations, old.name);
      result.report.push_back("kept: '" + old.name + "' is not in view; last known " +
                              (old.position ? "at " + vector_text(*old.position) + ", " : "") +
                              (where.empty() ? "on the table" : where));
      continue;
    }
    SceneObject& now = scene.objects[match_of_kept[k]];
    if (now.affordances != old.affordances)
      result.report.push_back("seen wins: '" + now.name + "' affordances as detected now, not as kept");
    const double d = horizontal_distance(old, now);
    const std::string was = relations_of(kept.relations, old.name);
    if (d < options.match_distance || d == inf) {
      if (!now.position) now.position = old.position;
      now.kept_grasp = old.kept_grasp;
    } else if (!was.empty()) {
      moved.insert(old.name);
      std::ostringstream s;
      s.precision(3);
      s << "seen wins: '" << now.name << "' is seen " << std::fixed << d << " m from its kept place; " << was
        << " dropped, it stands on the table";
      result.report.push_back(s.str());
    }
  }
  return moved;
}

// Relations: kept ones hold unless what is seen contradicts them (`moved`); the kept props join.
void carry_kept_relations(MergeResult& result, const KeptState& kept, const std::set<std::string>& moved) {
  SymbolicScene& scene = result.scene;
  for (const auto& r : kept.relations) {
    const bool moved_away = !r.args.empty() && moved.count(r.args[0]) && relation_of(r, r.args[0]);
    if (!moved_away) scene.relations.push_back(r);
  }
  for (const auto& p : kept.props)
    if (!scene.find_prop(p.name)) scene.props.push_back(p);
  // Facts about props or objects that are gone from both sides would name unknown objects in the problem.
  std::vector<pddl::Atom> known;
  for (const auto& r : scene.relations) {
    bool ok = true;
    for (const auto& a : r.args) ok = ok && (scene.find(a) || scene.find_prop(a));
    if (ok) known.push_back(r);
    else result.report.push_back("dropped: " + r.text() + " names an object that is neither seen nor kept");
  }
  scene.relations = std::move(known);
}

}  // namespace

MergeResult merge_kept_state(const SymbolicScene& seen, const KeptState& kept, const MergeOptions& options) {
  if (!(options.match_distance > 0)) throw std::invalid_argument("merge: match_distance must be > 0");
  MergeResult result;
  result.scene.objects = seen.objects;
  result.scene.props = seen.props;
  const std::vector<int> match_of_kept = match_kept_objects(result.scene.objects, kept, options);
  take_kept_names(result, kept, match_of_kept);
  const std::set<std::string> moved = carry_kept_objects(result, kept, match_of_kept, options);
  carry_kept_relations(result, kept, moved);
  return result;
}

}  // namespace affctx::arm
