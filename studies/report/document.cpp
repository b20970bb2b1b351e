#include "studies/report/document.h"

#include <fmt/format.h>

#include "studies/report/svg_plot.h"

namespace stewie::studies::doc {

Text::Text(std::string plain) : spans{{Span::Style::kPlain, std::move(plain)}} {}
Text::Text(const char* plain) : Text(std::string(plain)) {}
Text::Text(Span span) : spans{std::move(span)} {}
bool Text::empty() const {
  for (const Span& s : spans)
    if (!s.text.empty()) return false;
  return true;
}
Text& Text::operator+=(const Text& more) {
  spans.insert(spans.end(), more.spans.begin(), more.spans.end());
  return *this;
}
Text operator+(Text a, const Text& b) { return a += b; }

Text code(std::string s) { return Span{Span::Style::kCode, std::move(s)}; }
Text bold(std::string s) { return Span{Span::Style::kBold, std::move(s)}; }
Text alert(std::string s) { return Span{Span::Style::kAlert, std::move(s)}; }
Text pass(std::string s) { return Span{Span::Style::kPass, std::move(s)}; }
Text fail(std::string s) { return Span{Span::Style::kFail, std::move(s)}; }
Text error(std::string s) { return Span{Span::Style::kError, std::move(s)}; }

Cell picture(std::string svg) {
  Cell c;
  c.svg = std::move(svg);
  return c;
}

Table& Table::row(std::vector<Cell> cells, bool highlight) {
  rows.push_back({std::move(cells), highlight});
  return *this;
}

Block& Block::heading(int level, Text text) {
  elements.emplace_back(Heading{level, std::move(text)});
  return *this;
}
Block& Block::paragraph(Text text) {
  elements.emplace_back(Paragraph{std::move(text)});
  return *this;
}
Block& Block::list(std::vector<Text> items) {
  elements.emplace_back(List{std::move(items)});
  return *this;
}
Block& Block::table(Table table) {
  elements.emplace_back(std::move(table));
  return *this;
}
Block& Block::figure(std::string svg) { return figure(std::vector<std::string>{std::move(svg)}); }
Block& Block::figure(std::vector<std::string> svgs, Text caption) {
  elements.emplace_back(Figure{std::move(svgs), std::move(caption)});
  return *this;
}
Block& Block::append(Block more) {
  for (Element& e : more.elements) elements.push_back(std::move(e));
  return *this;
}

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// ---- Markdown ---------------------------------------------------------------------------

std::string markdown(const Text& t) {
  std::string out;
  for (const Span& s : t.spans) {
    switch (s.style) {
      case Span::Style::kPlain:
      case Span::Style::kPass: out += s.text; break;
      case Span::Style::kCode: out += "`" + s.text + "`"; break;
      case Span::Style::kBold:
      case Span::Style::kAlert:
      case Span::Style::kFail:
      case Span::Style::kError: out += "**" + s.text + "**"; break;
    }
  }
  return out;
}

std::string md_line(const std::vector<std::string>& cells) {
  std::string line = "|";
  for (const std::string& c : cells) line += c.empty() ? " |" : " " + c + " |";
  return line + "\n";
}

// The columns Markdown shows: all but those whose cells hold nothing but pictures.
std::vector<bool> md_columns(const Table& t) {
  std::vector<bool> pictures(t.header.size(), false), other(t.header.size(), false);
  for (const Row& r : t.rows) {
    std::size_t col = 0;
    for (const Cell& c : r.cells) {
      const bool picture = c.columns == 1 && c.text.empty() && !c.svg.empty();
      for (int k = 0; k < c.columns; ++k, ++col) {
        if (col >= pictures.size()) pictures.resize(col + 1, false), other.resize(col + 1, false);
        (picture ? pictures : other)[col] = true;
      }
    }
  }
  std::vector<bool> shown(pictures.size());
  for (std::size_t i = 0; i < shown.size(); ++i) shown[i] = other[i] || !pictures[i];
  return shown;
}

std::string markdown(const Table& t) {
  const std::vector<bool> shown = md_columns(t);
  std::vector<std::string> header;
  std::string rule = "|";
  for (std::size_t i = 0; i < t.header.size(); ++i) {
    if (!shown[i]) continue;
    header.push_back(markdown(t.header[i]));
    rule += "---|";
  }
  std::string out = md_line(header) + rule + "\n";
  for (const Row& r : t.rows) {
    std::vector<std::string> cells;
    std::size_t col = 0;
    for (const Cell& c : r.cells) {
      for (int k = 0; k < c.columns; ++k, ++col) {
        if (col < shown.size() && shown[col]) cells.push_back(k == 0 ? markdown(c.text) : "");
      }
    }
    out += md_line(cells);
  }
  return out + "\n";
}

// ---- HTML -------------------------------------------------------------------------------

std::string html(const Text& t) {
  std::string out;
  for (const Span& s : t.spans) {
    const std::string e = escape_html(s.text);
    switch (s.style) {
      case Span::Style::kPlain: out += e; break;
      case Span::Style::kCode: out += "<code>" + e + "</code>"; break;
      case Span::Style::kBold: out += "<b>" + e + "</b>"; break;
      case Span::Style::kAlert: out += "<span class=\"neg\">" + e + "</span>"; break;
      case Span::Style::kPass: out += "<span class=\"pass\">" + e + "</span>"; break;
      case Span::Style::kFail: out += "<span class=\"fail\">" + e + "</span>"; break;
      case Span::Style::kError: out += "<span class=\"err\">" + e + "</span>"; break;
    }
  }
  return out;
}

std::string html(const Table& t) {
  std::string out = "<table><tr>";
  for (const Text& h : t.header) out += "<th>" + html(h) + "</th>";
  out += "</tr>";
  for (const Row& r : t.rows) {
    out += r.highlight ? "<tr style=\"background:#f8d7d3\">" : "<tr>";
    for (const Cell& c : r.cells) {
      out += c.columns > 1 ? fmt::format("<td colspan={}>", c.columns) : std::string("<td>");
      out += html(c.text) + c.svg + "</td>";
    }
    out += "</tr>";
  }
  return out + "</table>";
}
}  // namespace

std::string to_markdown(const Block& block) {
  std::string out;
  for (const Element& e : block.elements) {
    out += std::visit(Overloaded{[](const Heading& h) { return std::string(h.level, '#') + " " + markdown(h.text) + "\n\n"; },
                                 [](const Paragraph& p) { return markdown(p.text) + "\n\n"; },
                                 [](const List& l) {
                                   std::string s;
                                   for (const Text& i : l.items) s += "- " + markdown(i) + "\n";
                                   return s + "\n";
                                 },
                                 [](const Table& t) { return markdown(t); },
                                 [](const Figure&) { return std::string(); }},
                      e);
  }
  return out;
}

std::string to_html(const Block& block) {
  std::string out;
  for (const Element& e : block.elements) {
    out += std::visit(Overloaded{[](const Heading& h) { return fmt::format("<h{0}>{1}</h{0}>", h.level, html(h.text)); },
                                 [](const Paragraph& p) { return "<p>" + html(p.text) + "</p>"; },
                                 [](const List& l) {
                                   std::string s = "<ul>";
                                   for (const Text& i : l.items) s += "<li>" + html(i) + "</li>";
                                   return s + "</ul>";
                                 },
                                 [](const Table& t) { return html(t); },
                                 [](const Figure& f) {
                                   std::string s = f.caption.empty() ? "<p>" : "<p>" + html(f.caption) + "</p><p>";
                                   for (std::size_t i = 0; i < f.svgs.size(); ++i) s += (i ? " " : "") + f.svgs[i];
                                   return s + "</p>";
                                 }},
                      e);
  }
  return out;
}

}  // namespace stewie::studies::doc
