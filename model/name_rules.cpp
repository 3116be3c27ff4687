#include "model/name_rules.h"

#include <sstream>

#include "core/config.h"

namespace affctx::train {
namespace {

std::vector<std::string> split_dots(const std::string& text) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t dot = text.find('.', start);
    parts.push_back(text.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// `*` any run, `?` one character, within one component. Iterative with one backtrack point (the classic
// wildcard matcher): linear in practice, no recursion.
bool component_matches(const std::string& glob, const std::string& text) {
  size_t g = 0, t = 0, star = std::string::npos, resume = 0;
  while (t < text.size()) {
    if (g < glob.size() && (glob[g] == '?' || glob[g] == text[t])) {
      ++g;
      ++t;
    } else if (g < glob.size() && glob[g] == '*') {
      star = g++;
      resume = t;
    } else if (star != std::string::npos) {
      g = star + 1;
      t = ++resume;
    } else {
      return false;
    }
  }
  while (g < glob.size() && glob[g] == '*') ++g;
  return g == glob.size();
}

// Whether pattern components [p, end) match a leading run of name components [n, end) (a dotted prefix).
// Recursion only at `**`, whose depth is bounded by the pattern's few components.
bool prefix_matches(const std::vector<std::string>& pattern, size_t p, const std::vector<std::string>& name,
                    size_t n) {
  for (; p < pattern.size(); ++p, ++n) {
    if (pattern[p] == "**") {
      for (size_t skip = n; skip <= name.size(); ++skip)
        if (prefix_matches(pattern, p + 1, name, skip)) return true;
      return false;
    }
    if (n >= name.size() || !component_matches(pattern[p], name[n])) return false;
  }
  return true;
}

struct Specificity {
  int components = 0;
  int literals = 0;
  bool operator==(const Specificity& o) const { return components == o.components && literals == o.literals; }
  bool operator>(const Specificity& o) const {
    return components != o.components ? components > o.components : literals > o.literals;
  }
};

Specificity specificity_of(const std::string& pattern) {
  Specificity s;
  for (const std::string& part : split_dots(pattern)) {
    if (part == "**") continue;
    ++s.components;
    for (const char c : part) s.literals += (c != '*' && c != '?');
  }
  return s;
}

std::string rule_text(const std::string& what, const NameRule& rule) {
  return (rule.origin.empty() ? std::string() : rule.origin + ": ") + what + "." + rule.pattern;
}

}  // namespace

bool name_pattern_matches(const std::string& pattern, const std::string& name) {
  return prefix_matches(split_dots(pattern), 0, split_dots(name), 0);
}

std::vector<int> decide_rules(const std::vector<NameRule>& rules, const std::vector<std::string>& names,
                              const std::string& what, bool require_each_matches) {
  std::vector<std::vector<std::string>> patterns;
  std::vector<Specificity> specificity;
  for (const NameRule& rule : rules) {
    patterns.push_back(split_dots(rule.pattern));
    specificity.push_back(specificity_of(rule.pattern));
  }
  std::vector<int> decided(names.size(), -1);
  std::vector<bool> matched_any(rules.size(), false);
  for (size_t i = 0; i < names.size(); ++i) {
    const std::vector<std::string> name = split_dots(names[i]);
    int best = -1;
    for (size_t r = 0; r < rules.size(); ++r) {
      if (!prefix_matches(patterns[r], 0, name, 0)) continue;
      matched_any[r] = true;
      if (best < 0 || specificity[r] > specificity[best]) {
        best = static_cast<int>(r);
      } else if (specificity[r] == specificity[best] && rules[r].pattern != rules[best].pattern) {
        throw ConfigError(rule_text(what, rules[best]) + " and " + rule_text(what, rules[r]) +
                          ": both match " + names[i] + " and neither is more specific; make one of them narrower");
      }
    }
    decided[i] = best;
  }
  if (require_each_matches) {
    for (size_t r = 0; r < rules.size(); ++r) {
      if (matched_any[r]) continue;
      // Show the names that share the rule's first component: usually the typo is visible at once.
      const std::string head = patterns[r].front();
      std::ostringstream near;
      int shown = 0;
      for (const std::string& n : names) {
        if (shown < 6 && (component_matches(head, split_dots(n).front()) || head == "**")) {
          near << (shown ? ", " : "") << n;
          ++shown;
        }
      }
      throw ConfigError(rule_text(what, rules[r]) + ": matches no parameter of this model" +
                        (shown ? " (names there: " + near.str() + ", ...)" : std::string()) +
                        "; a rule is a dotted-name prefix whose components may hold * and ? (e.g. backbone.conv1_*)");
    }
  }
  return decided;
}

std::vector<std::vector<std::string>> names_decided_by_each_rule(const std::vector<NameRule>& rules,
                                                                 const std::vector<std::string>& names,
                                                                 const std::string& what) {
  const std::vector<int> decided = decide_rules(rules, names, what, /*require_each_matches=*/false);
  std::vector<std::vector<std::string>> out(rules.size());
  for (size_t i = 0; i < names.size(); ++i)
    if (decided[i] >= 0) out[decided[i]].push_back(names[i]);
  return out;
}

std::vector<std::string> parameter_names(const std::vector<NamedParameter>& params) {
  std::vector<std::string> names;
  names.reserve(params.size());
  for (const auto& [name, var] : params) names.push_back(name);
  return names;
}

}  // namespace affctx::train
