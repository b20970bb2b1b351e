#pragma once
// A report as a document: headings, paragraphs, lists, tables and figures, written once (by the
// study report and by each case kind) and rendered twice, to report.md and to report.html.
// Text is plain text; the HTML renderer escapes it, so nothing upstream writes markup. A few
// inline styles mark code, emphasis and verdicts. Pictures (inline SVG) are HTML only: report.md
// leaves them out.

#include <string>
#include <variant>
#include <vector>

namespace stewie::studies::doc {

/// A run of text in one style. Markdown shows the emphasised styles in bold.
struct Span {
  enum class Style {
    kPlain,
    kCode,   ///< a file name or a key: `x`, <code>
    kBold,   ///< a lead-in: **x**, <b>
    kAlert,  ///< a value past its limit (a negative margin): **x**, highlighted
    kPass,   ///< a verdict: plain, green
    kFail,   ///< **x**, red
    kError,  ///< a case that could not be evaluated: **x**, purple
  };
  Style style = Style::kPlain;
  std::string text;
};

/// Text made of spans, joined with +: "Samples: " + doc::code(file) + ".".
struct Text {
  std::vector<Span> spans;

  Text() = default;
  Text(std::string plain);  // NOLINT(google-explicit-constructor): plain text is Text
  Text(const char* plain);  // NOLINT(google-explicit-constructor)
  Text(Span span);          // NOLINT(google-explicit-constructor)
  bool empty() const;
  Text& operator+=(const Text& more);
};
Text operator+(Text a, const Text& b);

Text code(std::string s);
Text bold(std::string s);
Text alert(std::string s);
Text pass(std::string s);
Text fail(std::string s);
Text error(std::string s);

/// A table cell: its text, the columns it spans (Markdown has no spans: the text, then empty
/// cells) and a picture (HTML only). A column holding nothing but pictures is HTML only.
struct Cell {
  Text text;
  int columns = 1;
  std::string svg;

  Cell() = default;
  Cell(Text t, int span = 1) : text(std::move(t)), columns(span) {}  // NOLINT(google-explicit-constructor)
  Cell(std::string t) : text(std::move(t)) {}                        // NOLINT(google-explicit-constructor)
  Cell(const char* t) : text(t) {}                                   // NOLINT(google-explicit-constructor)
};
/// A cell holding a picture.
Cell picture(std::string svg);

struct Row {
  std::vector<Cell> cells;
  bool highlight = false;  ///< shaded in HTML (say why in a cell too: Markdown has no shading)
};

struct Table {
  std::vector<Text> header;
  std::vector<Row> rows;
  Table& row(std::vector<Cell> cells, bool highlight = false);
};

struct Heading {
  int level = 2;
  Text text;
};
struct Paragraph {
  Text text;
};
struct List {
  std::vector<Text> items;
};
/// Pictures side by side (plots, drawings, heat maps), with a caption saying how to read them:
/// HTML only.
struct Figure {
  std::vector<std::string> svgs;
  Text caption;
};

using Element = std::variant<Heading, Paragraph, List, Table, Figure>;

/// An ordered run of elements: a kind's summary, a case's section, a whole report.
struct Block {
  std::vector<Element> elements;

  Block& heading(int level, Text text);
  Block& paragraph(Text text);
  Block& list(std::vector<Text> items);
  Block& table(Table table);
  Block& figure(std::string svg);
  Block& figure(std::vector<std::string> svgs, Text caption = {});
  Block& append(Block more);
};

std::string to_markdown(const Block& block);
/// The body's HTML: elements one after another, text escaped.
std::string to_html(const Block& block);

}  // namespace stewie::studies::doc
