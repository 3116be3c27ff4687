#include "pddl/sexpr.h"

#include <cctype>

#include "pddl/pddl.h"

namespace affctx::pddl {

Sexpr read_sexpr(const std::string& text, const std::string& source) {
  // An explicit stack of open lists: the reader itself never recurses, whatever the input.
  std::vector<Sexpr> open;
  Sexpr root;
  bool have_root = false;
  int line = 1, column = 1;
  size_t i = 0;
  auto advance = [&](size_t count) {
    for (size_t k = 0; k < count && i < text.size(); ++k, ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
  };
  auto finish = [&](Sexpr&& expr, int at_line, int at_column) {
    if (!open.empty()) {
      open.back().items.push_back(std::move(expr));
    } else if (have_root) {
      throw ParseError(source, at_line, at_column, "text after the end of the first expression");
    } else {
      root = std::move(expr);
      have_root = true;
    }
  };
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      advance(1);
    } else if (c == ';') {
      while (i < text.size() && text[i] != '\n') advance(1);
    } else if (c == '(') {
      if (open.size() >= static_cast<size_t>(kMaxSexprDepth))
        throw ParseError(source, line, column, "lists nested deeper than " + std::to_string(kMaxSexprDepth));
      Sexpr list;
      list.is_list = true;
      list.line = line;
      list.column = column;
      open.push_back(std::move(list));
      advance(1);
    } else if (c == ')') {
      if (open.empty()) throw ParseError(source, line, column, "unbalanced ')' with no '(' open");
      Sexpr list = std::move(open.back());
      open.pop_back();
      advance(1);
      const int at_line = list.line, at_column = list.column;
      finish(std::move(list), at_line, at_column);
    } else {
      Sexpr token;
      token.line = line;
      token.column = column;
      while (i < text.size()) {
        const char t = text[i];
        if (std::isspace(static_cast<unsigned char>(t)) || t == '(' || t == ')' || t == ';') break;
        token.atom += static_cast<char>(std::tolower(static_cast<unsigned char>(t)));
        advance(1);
      }
      const int at_line = token.line, at_column = token.column;
      finish(std::move(token), at_line, at_column);
    }
  }
  if (!open.empty())
    throw ParseError(source, open.back().line, open.back().column,
                     "unbalanced '(': no ')' closes it before the end of the text");
  if (!have_root) throw ParseError(source, line, column, "no expression (the text is empty or only comments)");
  return root;
}

}  // namespace affctx::pddl
