#include "pddl/types.h"

namespace affctx::pddl {

TypeHierarchy::TypeHierarchy(const std::vector<TypedName>& types) {
  for (const TypedName& t : types)
    if (t.name != "object") parent_[t.name] = t.type;
}

bool TypeHierarchy::is_a(const std::string& type, const std::string& ancestor) const {
  if (ancestor == "object") return declared(type);
  // The walk up is bounded by the number of types: the parser rejects cycles.
  std::string t = type;
  for (size_t steps = 0; steps <= parent_.size(); ++steps) {
    if (t == ancestor) return true;
    const auto up = parent_.find(t);
    if (up == parent_.end()) return false;
    t = up->second;
  }
  return false;
}

std::vector<std::string> TypeHierarchy::ancestors(const std::string& type) const {
  std::vector<std::string> chain{type};
  for (auto up = parent_.find(type); up != parent_.end() && chain.size() <= parent_.size() + 1;
       up = parent_.find(up->second))
    chain.push_back(up->second);
  if (chain.back() != "object") chain.push_back("object");
  return chain;
}

ObjectUniverse::ObjectUniverse(const Domain& domain, const Problem* problem) : types_(domain.types) {
  auto add = [&](const TypedName& object) {
    if (index_.emplace(object.name, static_cast<int>(objects_.size())).second) objects_.push_back(object);
  };
  for (const TypedName& c : domain.constants) add(c);
  if (problem)
    for (const TypedName& o : problem->objects) add(o);
  for (size_t k = 0; k < objects_.size(); ++k)
    for (const std::string& t : types_.ancestors(objects_[k].type)) by_type_[t].push_back(static_cast<int>(k));
}

int ObjectUniverse::index(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

const std::vector<int>& ObjectUniverse::objects_of(const std::string& type) const {
  static const std::vector<int> kNone;
  const auto it = by_type_.find(type);
  return it == by_type_.end() ? kNone : it->second;
}

}  // namespace affctx::pddl
