#include "report/table.h"

#include <algorithm>

#include <fmt/format.h>

#include "util/error.h"

namespace evalrun {
namespace {

// Characters, not bytes: "–" and "σ" are one column wide in a terminal.
size_t DisplayWidth(const std::string& text) {
  size_t width = 0;
  for (unsigned char c : text) width += (c & 0xC0) != 0x80;  // skip UTF-8 continuation bytes
  return width;
}

std::string Pad(const std::string& text, size_t width, bool right) {
  const size_t shown = DisplayWidth(text);
  if (shown >= width) return text;
  const std::string fill(width - shown, ' ');
  return right ? fill + text : text + fill;
}

std::string CsvCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string MarkdownEscape(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// booktabs: rules instead of vertical lines, as journals ask for.
std::string ToLatex(const Table& table, const std::string& comment) {
  std::string spec;
  for (size_t c = 0; c < table.header.size(); ++c)
    spec += c < table.right_align.size() && table.right_align[c] ? 'r' : 'l';
  auto line = [](const std::vector<std::string>& cells) {
    std::string out;
    for (size_t c = 0; c < cells.size(); ++c) out += (c ? " & " : "") + cells[c];
    return out + " \\\\\n";
  };
  std::string out = "% " + comment + "\n";
  out += "\\begin{tabular}{" + spec + "}\n\\toprule\n" + line(table.header) + "\\midrule\n";
  for (const auto& row : table.rows) out += line(row);
  return out + "\\bottomrule\n\\end{tabular}\n";
}

}  // namespace

std::string ToMarkdown(const Table& table) {
  const size_t columns = table.header.size();
  std::vector<size_t> width(columns, 3);
  for (size_t c = 0; c < columns; ++c) width[c] = std::max(width[c], DisplayWidth(table.header[c]));
  for (const auto& row : table.rows)
    for (size_t c = 0; c < columns && c < row.size(); ++c)
      width[c] = std::max(width[c], DisplayWidth(row[c]));
  auto right = [&table](size_t c) { return c < table.right_align.size() && table.right_align[c]; };
  std::string out = "|";
  for (size_t c = 0; c < columns; ++c) out += " " + Pad(table.header[c], width[c], right(c)) + " |";
  out += "\n|";
  for (size_t c = 0; c < columns; ++c)
    out += right(c) ? " " + std::string(width[c] - 1, '-') + ": |"
                    : " " + std::string(width[c], '-') + " |";
  out += "\n";
  for (const auto& row : table.rows) {
    out += "|";
    for (size_t c = 0; c < columns; ++c)
      out += " " + Pad(c < row.size() ? row[c] : "", width[c], right(c)) + " |";
    out += "\n";
  }
  return out;
}

std::string ToHtml(const Table& table) {
  auto right = [&table](size_t c) { return c < table.right_align.size() && table.right_align[c]; };
  std::string out = "<table class=\"sortable\"><thead><tr>";
  for (size_t c = 0; c < table.header.size(); ++c)
    out += (right(c) ? "<th class=\"num\">" : "<th>") + table.header[c] + "</th>";
  out += "</tr></thead><tbody>\n";
  for (const auto& row : table.rows) {
    out += "<tr>";
    for (size_t c = 0; c < table.header.size(); ++c)
      out += (right(c) ? "<td class=\"num\">" : "<td>") + (c < row.size() ? row[c] : "") + "</td>";
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string ToCsv(const Table& table) {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (size_t c = 0; c < cells.size(); ++c) out += (c ? "," : "") + CsvCell(cells[c]);
    out += "\n";
  };
  line(table.header);
  for (const auto& row : table.rows) line(row);
  return out;
}

std::vector<std::vector<std::string>> ParseCsv(const std::string& text, const std::string& source) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  size_t line = 1, quote_line = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      quote_line = line;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      ++line;
      if (any || !cell.empty()) {
        row.push_back(std::move(cell));
        rows.push_back(std::move(row));
      }
      row.clear();
      cell.clear();
      any = false;
    } else {
      cell += c;
      any = true;
    }
  }
  if (quoted)
    throw InputError(fmt::format("{}: line {}: expected a closing quote, found the end of the file",
                                 source, quote_line));
  if (any || !cell.empty()) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' ? ' ' : c;
    }
  }
  return out;
}

std::string PlainText(const std::string& text, TableFormat format) {
  switch (format) {
    case TableFormat::kLatex:
      return LatexEscape(text);
    case TableFormat::kMarkdown:
      return MarkdownEscape(text);
    case TableFormat::kHtml:
      return XmlEscape(text);
    case TableFormat::kCsv:
      break;
  }
  return text;
}

std::string Dash(TableFormat format) {
  return format == TableFormat::kLatex ? "--" : format == TableFormat::kCsv ? "" : "–";
}

std::string Bold(const std::string& text, TableFormat format) {
  if (format == TableFormat::kLatex) return "\\textbf{" + text + "}";
  if (format == TableFormat::kMarkdown) return "**" + text + "**";
  if (format == TableFormat::kHtml) return "<b>" + text + "</b>";
  return text;
}

std::string Render(const Table& table, TableFormat format, const std::string& latex_comment) {
  switch (format) {
    case TableFormat::kMarkdown:
      return ToMarkdown(table);
    case TableFormat::kLatex:
      return ToLatex(table, latex_comment);
    case TableFormat::kCsv:
      return ToCsv(table);
    case TableFormat::kHtml:
      return ToHtml(table);
  }
  return "";
}

}  // namespace evalrun
