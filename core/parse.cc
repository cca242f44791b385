#include "core/parse.h"

#include <fast_float/fast_float.h>

#include <charconv>
#include <cmath>

namespace anisofit {
namespace {

// Whether a decimal text (already read as a number) has a nonzero digit before its exponent:
// a zero then is an underflow, not the value written.
bool nonzero_mantissa(const char* begin, const char* end) {
  for (const char* p = begin; p != end && *p != 'e' && *p != 'E'; ++p) {
    if (*p >= '1' && *p <= '9') return true;
  }
  return false;
}

}  // namespace

namespace parse_detail {

bool decimal_to_double(bool negative, std::int64_t q, std::uint64_t w, double* out) {
  using Format = fast_float::binary_format<double>;
  const fast_float::adjusted_mantissa am = fast_float::compute_float<Format>(q, w);
  if (am.power2 < 0) return false;  // fast_float's own digit comparison decides
  double v = 0.0;
  fast_float::to_float(negative, am, v);
  if (v == 0.0 && w != 0) return false;  // an underflow: parse_double says so
  *out = v;
  return true;
}

}  // namespace parse_detail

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
  // fast_float is the algorithm of libstdc++'s std::from_chars without its library call
  // and checks: about a tenth less time for the 17-digit values a writer of shortest
  // round-trip numbers gives. It returns the infinity or zero of a value beyond a double
  // where std::from_chars says result_out_of_range; that is told here as std::from_chars
  // tells it.
  const auto [ptr, ec] = fast_float::from_chars(begin, end, *out);
  if (ec != std::errc()) return ec;
  if (ptr != end) return std::errc::invalid_argument;
  if (std::isinf(*out)) {
    const char* letters = begin + (*begin == '-');
    if (*letters != 'i' && *letters != 'I') return std::errc::result_out_of_range;
  } else if (*out == 0.0 && nonzero_mantissa(begin, end)) {
    return std::errc::result_out_of_range;
  }
  return std::errc();
}

const char* parse_finite_prefix(const char* begin, const char* end, double* out) {
  if (const char* plain = parse_plain_decimal(begin, end, out)) {
    if (plain == end || (*plain != 'e' && *plain != 'E' && *plain != '.')) return plain;
  }
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && (*begin == '-' || *begin == '+')) return nullptr;
  }
  if (begin == end) return nullptr;
  const auto [ptr, ec] = fast_float::from_chars(begin, end, *out);
  if (ec != std::errc() || !std::isfinite(*out)) return nullptr;
  if (*out == 0.0 && nonzero_mantissa(begin, ptr)) return nullptr;  // an underflow
  return ptr;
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
