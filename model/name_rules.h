// Rules over parameter names, as the solver's `lr_mult` and `decay_mult` maps write them, and the one matching rule
// they all follow:
//   - A pattern is split at its dots into components, like the names ("backbone.conv1_1.weight").
//   - Within a component, `*` matches any run of characters and `?` one character; a component `**` matches any
//     number (zero included) of whole components. Everything else matches itself.
//   - A pattern matches a name when it matches the whole name or the name cut after one of its dots: a pattern is
//     a dotted-name prefix. `backbone.conv1_1` matches backbone.conv1_1.weight and .bias, `backbone.conv1_*`
//     matches conv1_1 and conv1_2 (not conv10_1: `_` is literal), `**.bias` every bias; `backbone.conv1` matches
//     nothing, since no name has a component `conv1`.
//   - Where several rules match a name, the most specific decides: the most components, then the most literal
//     characters; two different rules equally specific for one name are an error (say which one you mean).
//   - A rule that matches no parameter of the model is an error naming the rule and the file and line it came
//     from: a rule that silently does nothing is how the paper configs once froze nothing.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "layers/module.h"

namespace affctx::train {

// One parameter group of the SGD solver (train/sgd.h), as the experiment's solver rules decide it:
// Applies to a parameter whose name equals `prefix` or starts with `prefix` + "." ("backbone.conv1" matches
// "backbone.conv1.weight" but not "backbone.conv10.weight"). An empty prefix matches everything. When several rules
// match, the longest prefix wins.
struct ParamGroupRule {
  std::string prefix;
  float lr_mult = 1.0f;
  float decay_mult = 1.0f;
};

struct NameRule {
  NameRule(std::string pattern_ = {}, double value_ = 1.0, std::string origin_ = {})
      : pattern(std::move(pattern_)), value(value_), origin(std::move(origin_)) {}
  std::string pattern;
  double value;
  std::string origin;  // "configs/base_paper.yaml:91" (Config::origin), for messages; may be empty
  bool operator==(const NameRule& o) const { return pattern == o.pattern && value == o.value; }
};

// Whether `pattern` matches `name` under the rule above.
bool name_pattern_matches(const std::string& pattern, const std::string& name);

// Which rule decides each of `names`: index into `rules`, or -1 where none matches. Throws ConfigError when two
// equally specific rules match one name, and, with `require_each_matches`, when a rule matches no name at all
// (`what` names the map in the message: "solver.lr_mult").
std::vector<int> decide_rules(const std::vector<NameRule>& rules, const std::vector<std::string>& names,
                              const std::string& what, bool require_each_matches = true);

// The names each rule decides (not merely matches), in the order of `names`: the freeze table.
std::vector<std::vector<std::string>> names_decided_by_each_rule(const std::vector<NameRule>& rules,
                                                                 const std::vector<std::string>& names,
                                                                 const std::string& what);

std::vector<std::string> parameter_names(const std::vector<NamedParameter>& params);

}  // namespace affctx::train
