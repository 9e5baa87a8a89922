#pragma once

#include <string>
#include <vector>

namespace evalrun {

enum class TableFormat { kMarkdown, kLatex, kCsv, kHtml };

// A plain table of text cells; the writers below give it each output format.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> right_align;  // per column; numbers read better right-aligned

  void AddRow(std::vector<std::string> cells) { rows.push_back(std::move(cells)); }
};

// GitHub-flavoured Markdown, columns padded so the text form is readable in a terminal too.
std::string ToMarkdown(const Table& table);
// An HTML <table class="sortable"> (header in <thead>, right-aligned columns with class
// "num"). Cells are HTML already: the caller escapes text (XmlEscape) and may mark it up.
std::string ToHtml(const Table& table);
// RFC 4180 CSV: cells with commas, quotes or newlines are quoted.
std::string ToCsv(const Table& table);
// Parses RFC 4180 CSV (what ToCsv writes): quoted cells may hold commas, quotes ("") and
// newlines. Throws InputError naming `source` on an unterminated quote.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text, const std::string& source);

// `table` in `format`; LaTeX is a booktabs tabular after a "% latex_comment" line.
std::string Render(const Table& table, TableFormat format, const std::string& latex_comment);
// Plain text as a cell of `format` (escaped for LaTeX, Markdown's '|' and HTML; CSV as is).
std::string PlainText(const std::string& text, TableFormat format);
std::string Bold(const std::string& text, TableFormat format);
// An empty cell's mark: "–" (LaTeX "--", CSV nothing).
std::string Dash(TableFormat format);

// Text for XML and SVG content and attribute values: & < > " ' escaped, and the control
// characters XML 1.0 does not allow (all but tab and newline) replaced by spaces.
std::string XmlEscape(const std::string& text);

}  // namespace evalrun
