// Walking a text file's lines, for the readers of line-based formats (CSV, ALTA, ASTM).
#pragma once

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

}  // namespace anisofit
