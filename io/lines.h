// Walking a text file's lines, for the readers of line-based formats (CSV, ALTA, ASTM).
#pragma once

#include <cstddef>
#include <cstring>
#include <string_view>

namespace anisofit {

// Calls f(line, ended_by_newline) for each physical line of `text` in order, without its
// "\n" or "\r\n"; the last line may lack its line end (ended_by_newline false). A caller that
// counts the calls has the 1-based line number of each, and line.data() - text.data() is the
// line's byte offset.
template <typename F>
void for_each_line(std::string_view text, F f) {
  const char* p = text.data();
  const char* const end = p + text.size();
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', end - p));
    std::string_view line(p, (nl == nullptr ? end : nl) - p);
    p = nl == nullptr ? end : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(line, nl != nullptr);
  }
}

struct LineCount {
  std::size_t lines = 0;        // physical lines, as for_each_line gives them
  std::size_t not_numbers = 0;  // lines that do not start with a digit, a sign or a point
};

// Counts the lines of `text` in one pass from line end to line end (memchr), looking only at
// the first byte of each: a reader that must know more of the lines that do not start as a
// number (blank, a comment, indented) walks them itself when there are any.
inline LineCount count_lines(std::string_view text) {
  const auto starts_number = [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return static_cast<unsigned char>(c - '0') < 10 || c == '-' || c == '+' || c == '.';
  };
  LineCount count;
  const char* p = text.data();
  const char* const end = p + text.size();
  if (p == end) return count;
  count.lines = 1;
  count.not_numbers = starts_number(*p) ? 0 : 1;
  while (const char* nl = static_cast<const char*>(std::memchr(p, '\n', end - p))) {
    p = nl + 1;
    if (p == end) break;  // a line end at the end starts no line
    ++count.lines;
    count.not_numbers += starts_number(*p) ? 0 : 1;
  }
  return count;
}

}  // namespace anisofit
