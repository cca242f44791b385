#include "core/parse.h"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace anisofit {
namespace {

// Exact powers of ten: every one up to 1e22 is a double without rounding.
constexpr double kExactPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                  1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                  1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr int kMaxExactPow10 = 22;
constexpr std::uint64_t kMaxExactInteger = std::uint64_t{1} << 53;

// The common plain decimal ("45.25", "-0.0026054442173035", "180"): an optional sign, digits,
// and optionally '.' and more digits, at most 19 digits in all. When the digits as an integer
// w fit a double exactly (w <= 2^53) and there are at most 22 after the point, w / 10^k is
// one correctly rounded IEEE division of two exact doubles (Clinger's fast path), so the
// result is the correctly rounded value of the text, which is what std::from_chars returns.
// Returns false, leaving *out alone, for anything else (exponents, more digits, "1.", ".5",
// "inf", "nan", junk): std::from_chars decides those.
bool parse_plain_decimal(const char* p, const char* end, double* out) {
  bool negative = false;
  if (p != end && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  const char* const digits_begin = p;
  std::uint64_t w = 0;
  while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
    w = w * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  const char* const int_end = p;
  if (int_end == digits_begin) return false;
  int fraction = 0;
  if (p != end && *p == '.') {
    ++p;
    const char* const frac_begin = p;
    while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
      w = w * 10 + static_cast<unsigned>(*p - '0');
      ++p;
    }
    fraction = static_cast<int>(p - frac_begin);
    if (fraction == 0) return false;
  }
  // 19 digits cannot overflow 64 bits; more might have.
  if (p != end || (int_end - digits_begin) + fraction > 19) return false;
  if (w > kMaxExactInteger || fraction > kMaxExactPow10) return false;
  double v = static_cast<double>(w);
  if (fraction > 0) v /= kExactPow10[fraction];
  *out = negative ? -v : v;
  return true;
}

}  // namespace

std::errc parse_double(const char* begin, const char* end, double* out) {
  if (parse_plain_decimal(begin, end, out)) return std::errc();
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
