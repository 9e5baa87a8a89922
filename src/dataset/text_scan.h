#pragma once

// Locale-independent scanning of the text model formats (OBJ, MTL, ASCII PLY).

#include <charconv>
#include <string_view>
#include <system_error>
#include <vector>

namespace evalrun {

// Walks a text buffer line by line ("\n" or "\r\n"), counting lines from 1.
class LineScanner {
 public:
  explicit LineScanner(std::string_view text) : text_(text) {}

  bool Next(std::string_view* line) {
    if (position_ >= text_.size()) return false;
    size_t end = text_.find('\n', position_);
    if (end == std::string_view::npos) end = text_.size();
    *line = text_.substr(position_, end - position_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    position_ = end + 1;
    ++line_number_;
    return true;
  }
  int line_number() const { return line_number_; }
  size_t position() const { return position_; }  // where the next line starts

 private:
  std::string_view text_;
  size_t position_ = 0;
  int line_number_ = 0;
};

inline bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// Splits on blanks into `tokens` (cleared first).
inline void SplitBlanks(std::string_view s, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && IsBlank(s[i])) ++i;
    const size_t start = i;
    while (i < s.size() && !IsBlank(s[i])) ++i;
    if (i > start) tokens->push_back(s.substr(start, i - start));
  }
}

// Whole-token parses; "nan" and "inf" parse (callers reject non-finite values with context).
template <typename T>
bool ParseNumber(std::string_view token, T* out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *out);
  return error == std::errc() && end == token.data() + token.size() && !token.empty();
}

}  // namespace evalrun
