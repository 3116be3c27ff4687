// The objects a problem's variables range over and the type hierarchy they are typed by: the domain's constants
// and the problem's objects, each with its declared type, and every type's ancestors up to `object`. Requires a
// Domain whose types form a tree (parse_domain guarantees it); guarantees objects_of(t) lists, in declaration
// order (constants first), every object whose type is t or a descendant of t.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "pddl/pddl.h"

namespace affctx::pddl {

class TypeHierarchy {
 public:
  explicit TypeHierarchy(const std::vector<TypedName>& types);
  bool declared(const std::string& type) const { return type == "object" || parent_.count(type) > 0; }
  bool is_a(const std::string& type, const std::string& ancestor) const;  // type == ancestor or a descendant
  std::vector<std::string> ancestors(const std::string& type) const;       // type itself first, `object` last

 private:
  std::unordered_map<std::string, std::string> parent_;
};

class ObjectUniverse {
 public:
  ObjectUniverse(const Domain& domain, const Problem* problem);  // without a problem: the constants alone
  const TypeHierarchy& types() const { return types_; }
  const std::vector<TypedName>& objects() const { return objects_; }
  int index(const std::string& name) const;  // -1 when no such object
  const std::vector<int>& objects_of(const std::string& type) const;  // empty for an unknown type

 private:
  TypeHierarchy types_;
  std::vector<TypedName> objects_;
  std::unordered_map<std::string, int> index_;
  std::unordered_map<std::string, std::vector<int>> by_type_;
};

}  // namespace affctx::pddl
