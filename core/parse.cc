#include "core/parse.h"

#include <charconv>
#include <cmath>

namespace anisofit {

std::errc parse_double(const char* begin, const char* end, double* out) {
  double plain = 0.0;
  const char* const plain_end = parse_plain_decimal(begin, end, &plain);
  if (plain_end != nullptr && plain_end == end) {
    *out = plain;
    return std::errc();
  }
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin == end || *begin == '-' || *begin == '+') return std::errc::invalid_argument;
  }
  const auto [ptr, ec] = std::from_chars(begin, end, *out);
  if (ec != std::errc()) return ec;
  return ptr == end ? std::errc() : std::errc::invalid_argument;
}

std::optional<double> parse_finite(std::string_view text) {
  double v = 0.0;
  if (parse_double(text.data(), text.data() + text.size(), &v) != std::errc()) return {};
  if (!std::isfinite(v)) return {};
  return v;
}

std::optional<std::uint64_t> parse_count(std::string_view text) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  if (b == e || *b == '-' || *b == '+') return {};
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e) return {};
  return v;
}

}  // namespace anisofit
