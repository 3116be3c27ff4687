// Text for the cells of the tables the project writes (eval's paper tables, the trials' tables): one escaping rule
// per format, so a method or object name a user gives ("AffContext_v2 & more") is printed as typed.
#pragma once

#include <string>

namespace affctx {

// `text` as LaTeX body text: the ten special characters & % $ # _ { } ~ ^ \ are escaped (\&, \%, \$, \#, \_, \{, \},
// \textasciitilde{}, \textasciicircum{}, \textbackslash{}); everything else is kept.
std::string latex_escape(const std::string& text);

// `text` as one cell of a Markdown (GitHub) table: | becomes \| and a line break a space, so the cell stays one cell.
std::string markdown_escape(const std::string& text);

}  // namespace affctx
