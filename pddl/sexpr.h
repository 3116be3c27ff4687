// The s-expressions PDDL is written in: atoms (lower-cased, since PDDL is case-insensitive) and lists, each with
// the line and column it starts at so that the domain/problem builder can name the place of an error.
// Guarantees nesting of at most kMaxSexprDepth lists, so code walking the tree may recurse.
#pragma once

#include <string>
#include <vector>

namespace affctx::pddl {

inline constexpr int kMaxSexprDepth = 500;

struct Sexpr {
  bool is_list = false;
  std::string atom;            // !is_list
  std::vector<Sexpr> items;    // is_list
  int line = 0, column = 0;    // 1-based, of the atom's first character or the list's '('
};

// The one expression `text` holds (comments run from ';' to the end of the line). Unbalanced parentheses,
// an empty text, text after the expression or nesting deeper than kMaxSexprDepth are a ParseError.
Sexpr read_sexpr(const std::string& text, const std::string& source);

}  // namespace affctx::pddl
