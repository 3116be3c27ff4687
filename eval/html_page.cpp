#include "eval/html_page.h"

#include <algorithm>
#include <cstdint>
#include <sstream>

namespace affctx::eval {
namespace {

// Plain, print-friendly, readable on a laptop: one column of sections, tables that scroll sideways when wide.
constexpr const char* kStyle = R"CSS(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0; color: #1d1d1f;
       background: #fafafa; line-height: 1.45; }
header { background: #24292f; color: #fff; padding: 18px 32px; }
header h1 { margin: 0; font-size: 22px; font-weight: 600; }
header p { margin: 4px 0 0; color: #c9d1d9; font-size: 14px; }
nav { padding: 8px 32px; background: #fff; border-bottom: 1px solid #ddd; position: sticky; top: 0; z-index: 1; }
nav a { margin-right: 18px; color: #0969da; text-decoration: none; font-size: 14px; }
main { padding: 8px 32px 48px; max-width: 1400px; }
section { background: #fff; border: 1px solid #e1e4e8; border-radius: 6px; padding: 8px 20px 16px; margin: 18px 0; }
h2 { font-size: 19px; border-bottom: 1px solid #eee; padding-bottom: 6px; }
h3 { font-size: 16px; margin-top: 20px; }
h4 { font-size: 14px; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; font-size: 13px; margin: 8px 0 12px; }
th, td { border: 1px solid #d0d7de; padding: 3px 8px; }
th { background: #f6f8fa; font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
table.facts td:first-child { color: #57606a; white-space: nowrap; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace; font-size: 12px; }
pre { background: #f6f8fa; padding: 10px; overflow-x: auto; border-radius: 4px; }
details summary { cursor: pointer; color: #0969da; margin: 6px 0; }
.panels { display: grid; grid-template-columns: repeat(auto-fill, minmax(380px, 1fr)); gap: 10px; }
figure.panel { margin: 0; border: 1px solid #eee; border-radius: 4px; background: #fff; }
figure.panel svg { width: 100%; height: auto; display: block; }
.gallery-row { display: grid; grid-template-columns: repeat(3, minmax(260px, 1fr)); gap: 10px; margin-bottom: 14px; }
figure.shot { margin: 0; }
figure.shot img { width: 100%; border: 1px solid #ddd; border-radius: 3px; cursor: zoom-in; }
figure.shot img.zoomed { position: fixed; inset: 2% 2% auto 2%; width: 96%; z-index: 2; cursor: zoom-out;
                         box-shadow: 0 0 0 100vmax rgba(0, 0, 0, 0.6); }
figure.shot figcaption { font-size: 12px; color: #57606a; }
.note { color: #57606a; font-size: 13px; }
.warning { color: #9a6700; background: #fff8c5; padding: 6px 10px; border-radius: 4px; }
)CSS";

// A picture enlarges on a click and shrinks on the next one (or on Escape): the only behaviour the page has.
constexpr const char* kScript = R"JS(
document.addEventListener('click', function (event) {
  var target = event.target;
  if (!(target instanceof HTMLImageElement) || !target.closest('figure.shot')) return;
  var open = document.querySelector('img.zoomed');
  if (open && open !== target) open.classList.remove('zoomed');
  target.classList.toggle('zoomed');
});
document.addEventListener('keydown', function (event) {
  if (event.key !== 'Escape') return;
  var open = document.querySelector('img.zoomed');
  if (open) open.classList.remove('zoomed');
});
)JS";

// `code` and **bold** in text that is escaped already.
std::string inline_markup(const std::string& escaped) {
  std::string out;
  bool code = false, bold = false;
  for (size_t i = 0; i < escaped.size(); ++i) {
    if (escaped[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && escaped.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else {
      out += escaped[i];
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</strong>";
  return out;
}

// A pipe-table row's cells, trimmed; "\|" is a pipe inside a cell (core/table_text.h escapes it so).
std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  size_t begin = line.find('|') + 1, end = line.find_last_of('|');
  if (end <= begin) end = line.size();
  for (size_t i = begin; i < end; ++i) {
    if (line[i] == '\\' && i + 1 < end && line[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (line[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  cells.push_back(cell);
  for (std::string& c : cells) {
    const size_t first = c.find_first_not_of(' '), last = c.find_last_not_of(' ');
    c = first == std::string::npos ? "" : c.substr(first, last - first + 1);
  }
  return cells;
}

bool is_alignment_row(const std::string& line) {
  if (line.find('-') == std::string::npos) return false;
  for (char c : line)
    if (c != '|' && c != '-' && c != ':' && c != ' ') return false;
  return true;
}

std::string render_table(const std::vector<std::string>& lines) {
  const std::vector<std::string> header = table_cells(lines[0]);
  std::vector<bool> right(header.size(), false);
  size_t first_body = 1;
  if (lines.size() > 1 && is_alignment_row(lines[1])) {
    const std::vector<std::string> align = table_cells(lines[1]);
    for (size_t c = 0; c < align.size() && c < right.size(); ++c)
      right[c] = !align[c].empty() && align[c].back() == ':' && align[c].front() != ':';
    first_body = 2;
  }
  auto cell_class = [&](size_t c) { return c < right.size() && right[c] ? std::string(" class=\"num\"") : ""; };
  std::ostringstream out;
  out << "<div class=\"scroll\"><table>\n<thead><tr>";
  for (size_t c = 0; c < header.size(); ++c)
    out << "<th" << cell_class(c) << ">" << inline_markup(html_escape(header[c])) << "</th>";
  out << "</tr></thead>\n<tbody>\n";
  for (size_t r = first_body; r < lines.size(); ++r) {
    const std::vector<std::string> cells = table_cells(lines[r]);
    out << "<tr>";
    for (size_t c = 0; c < cells.size(); ++c)
      out << "<td" << cell_class(c) << ">" << inline_markup(html_escape(cells[c])) << "</td>";
    out << "</tr>\n";
  }
  out << "</tbody></table></div>\n";
  return out.str();
}

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(std::string_view bytes) {
  static const char* const alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? alphabet[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

std::string inline_image(std::string_view bytes, const std::string& mime, const std::string& alt,
                         const std::string& css_class) {
  return "<img" + (css_class.empty() ? std::string() : " class=\"" + html_escape(css_class) + "\"") + " alt=\"" +
         html_escape(alt) + "\" src=\"data:" + mime + ";base64," + base64(bytes) + "\">";
}

std::string markdown_to_html(const std::string& markdown) {
  std::vector<std::string> lines;
  std::istringstream in(markdown);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  std::ostringstream out;
  std::string paragraph;
  auto end_paragraph = [&] {
    if (!paragraph.empty()) out << "<p>" << inline_markup(html_escape(paragraph)) << "</p>\n";
    paragraph.clear();
  };
  for (size_t i = 0; i < lines.size();) {
    const std::string& line = lines[i];
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos) {
      end_paragraph();
      ++i;
      continue;
    }
    if (line[first] == '|') {
      end_paragraph();
      std::vector<std::string> table;
      while (i < lines.size() && !lines[i].empty() && lines[i][lines[i].find_first_not_of(' ')] == '|')
        table.push_back(lines[i++]);
      out << render_table(table);
      continue;
    }
    if (line[first] == '#') {
      const size_t hashes = line.find_first_not_of('#', first) - first;
      if (hashes <= 6 && first + hashes < line.size() && line[first + hashes] == ' ') {
        end_paragraph();
        // Page sections are <h2>; a document's own headings sit below them.
        const size_t level = std::min<size_t>(6, hashes + 2);
        out << "<h" << level << ">" << inline_markup(html_escape(line.substr(first + hashes + 1))) << "</h" << level
            << ">\n";
        ++i;
        continue;
      }
    }
    if ((line[first] == '-' || line[first] == '*') && line.compare(first + 1, 1, " ") == 0) {
      end_paragraph();
      out << "<ul>\n";
      while (i < lines.size()) {
        const size_t at = lines[i].find_first_not_of(' ');
        if (at == std::string::npos || (lines[i][at] != '-' && lines[i][at] != '*') ||
            lines[i].compare(at + 1, 1, " ") != 0)
          break;
        out << "<li>" << inline_markup(html_escape(lines[i].substr(at + 2))) << "</li>\n";
        ++i;
      }
      out << "</ul>\n";
      continue;
    }
    paragraph += (paragraph.empty() ? "" : " ") + line.substr(first);
    ++i;
  }
  end_paragraph();
  return out.str();
}

std::string panel_grid(const std::vector<std::string>& svgs) {
  std::string out = "<div class=\"panels\">\n";
  for (const std::string& svg : svgs) out += "<figure class=\"panel\">" + svg + "</figure>\n";
  return out + "</div>\n";
}

HtmlPage::HtmlPage(std::string title, std::string subtitle)
    : title_(std::move(title)), subtitle_(std::move(subtitle)) {}

void HtmlPage::add_section(const std::string& id, const std::string& heading, const std::string& body_html) {
  sections_.push_back({id, heading, body_html});
}

std::string HtmlPage::text() const {
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      << "<title>" << html_escape(title_) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
      << "<header><h1>" << html_escape(title_) << "</h1>";
  if (!subtitle_.empty()) out << "<p>" << html_escape(subtitle_) << "</p>";
  out << "</header>\n<nav>";
  for (const Section& s : sections_) out << "<a href=\"#" << s.id << "\">" << html_escape(s.heading) << "</a>";
  out << "</nav>\n<main>\n";
  for (const Section& s : sections_)
    out << "<section id=\"" << s.id << "\">\n<h2>" << html_escape(s.heading) << "</h2>\n" << s.body << "</section>\n";
  out << "</main>\n<script>" << kScript << "</script>\n</body>\n</html>\n";
  return out.str();
}

}  // namespace affctx::eval
