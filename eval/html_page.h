// A self-contained HTML page: sections with a table of contents, the style and the little script inline, images
// inline as data: URIs, figures as inline SVG. It opens from disk with no network, so a run folder can be mailed or
// archived as is. The text of every section is escaped here or by its maker; nothing of a user's is pasted raw.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace affctx::eval {

// &, <, >, " and ' as entities.
std::string html_escape(std::string_view text);

// RFC 4648 base64 (with padding).
std::string base64(std::string_view bytes);

// <img> holding `bytes` (an encoded JPEG, PNG, ...) as a data: URI.
std::string inline_image(std::string_view bytes, const std::string& mime, const std::string& alt,
                         const std::string& css_class = "");

// The Markdown this project writes (scores.md, the trial tables): # headings, GitHub pipe tables with their
// alignment row, bullet lists, paragraphs, `code` and **bold**, as HTML. Anything else stays text (escaped).
std::string markdown_to_html(const std::string& markdown);

// Figures laid out as small multiples: each SVG in a <figure class="panel">, all in one <div class="panels">.
std::string panel_grid(const std::vector<std::string>& svgs);

// A page of sections in the order added; text() is the whole document.
class HtmlPage {
 public:
  explicit HtmlPage(std::string title, std::string subtitle = "");
  // `body_html` is HTML already (escaped by its maker); `id` must be a plain word (it becomes an anchor).
  void add_section(const std::string& id, const std::string& heading, const std::string& body_html);
  std::string text() const;

 private:
  struct Section {
    std::string id, heading, body;
  };
  std::string title_, subtitle_;
  std::vector<Section> sections_;
};

}  // namespace affctx::eval
