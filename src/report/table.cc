#include "report/table.h"

#include <algorithm>

namespace evalrun {
namespace {

std::string Pad(const std::string& text, size_t width, bool right) {
  if (text.size() >= width) return text;
  const std::string fill(width - text.size(), ' ');
  return right ? fill + text : text + fill;
}

std::string CsvCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

std::string ToMarkdown(const Table& table) {
  const size_t columns = table.header.size();
  std::vector<size_t> width(columns, 3);
  for (size_t c = 0; c < columns; ++c) width[c] = std::max(width[c], table.header[c].size());
  for (const auto& row : table.rows)
    for (size_t c = 0; c < columns && c < row.size(); ++c)
      width[c] = std::max(width[c], row[c].size());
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

}  // namespace evalrun
