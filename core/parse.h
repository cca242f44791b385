// Text to numbers, one way everywhere: the whole text must be the number (no trailing
// characters, no spaces), a leading '+' is accepted, and the result is finite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <system_error>

namespace anisofit {

// std::from_chars for a double over [begin, end) plus an optional leading '+' (the same
// doubles and errors; fast_float's from_chars does the work). Returns
// std::errc() on success, result_out_of_range for a value beyond a double, and
// invalid_argument when the text is not entirely a number. Plain decimals are read by
// parse_plain_decimal, which gives the same double.
std::errc parse_double(const char* begin, const char* end, double* out);

namespace parse_detail {
// Powers of ten that are doubles without rounding (all up to 1e22).
inline constexpr double kExactPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                         1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                         1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
}  // namespace parse_detail

namespace parse_detail {
// w * 10^q as the nearest double (fast_float's Eisel-Lemire step, the one std::from_chars
// takes after reading the digits), for w of at most 19 digits; false, *out untouched, in the
// rare case that needs the digits themselves, and for a nonzero w that underflows to 0.
bool decimal_to_double(bool negative, std::int64_t q, std::uint64_t w, double* out);
}  // namespace parse_detail

// The common plain decimal at the start of [begin, end) ("45.25", "-0.0026054442173035",
// "180"): an optional sign, digits, and optionally '.' and more digits, at most 19 of them
// from the first nonzero one. The digits as an integer w and the count k after the point
// give the value w / 10^k: when w fits a double exactly (w <= 2^53) and k <= 22, by one
// correctly rounded IEEE division of two exact doubles (Clinger's fast path); otherwise (the
// 17 digits of a shortest round-trip writer) by fast_float's Eisel-Lemire step. Both give the
// correctly rounded value, which is what std::from_chars gives. Returns the end of the
// number, having set *out, or nullptr for anything else (more digits, an exponent, "1.",
// ".5", "inf", no number at all): parse_double decides those. Inline for the CSV reader's
// hot loop, which then needs no separate search for the comma, nor a second reading.
inline const char* parse_plain_decimal(const char* begin, const char* end, double* out) {
  const char* p = begin;
  const bool negative = p != end && *p == '-';
  if (p != end && (*p == '-' || *p == '+')) ++p;
  const char* const digits = p;
  std::uint64_t w = 0;
  int significant = 0;  // digits from the first nonzero one: at most 19 fit w
  while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
    w = w * 10 + static_cast<unsigned char>(*p - '0');
    significant += w != 0;
    ++p;
  }
  if (p == digits) return nullptr;
  std::ptrdiff_t fraction = 0;
  if (p != end && *p == '.') {
    const char* const point = ++p;
    while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
      w = w * 10 + static_cast<unsigned char>(*p - '0');
      significant += w != 0;
      ++p;
    }
    fraction = p - point;
    if (fraction == 0) return nullptr;
  }
  if (significant > 19) return nullptr;  // w may have overflowed
  if (w <= (std::uint64_t{1} << 53) && fraction <= 22) {
    const double v = static_cast<double>(w) / parse_detail::kExactPow10[fraction];
    *out = negative ? -v : v;
    return p;
  }
  return parse_detail::decimal_to_double(negative, -static_cast<std::int64_t>(fraction), w, out)
             ? p
             : nullptr;
}

// The finite number at the start of [begin, end), as parse_double would read it if the text
// ended there: returns the end of the number, having set *out, or nullptr where
// parse_double would refuse the text or give something other than a finite double (no
// number, a leading blank, an infinity or NaN, a value beyond a double). For a
// reader that finds the number's end by reading it, and only then looks for what follows.
const char* parse_finite_prefix(const char* begin, const char* end, double* out);

// The whole of `text` as a finite double, or nothing.
std::optional<double> parse_finite(std::string_view text);

// The whole of `text` as a non-negative integer that fits in 64 bits, or nothing
// ("-1", "1.5", "1e3" and "" give nothing).
std::optional<std::uint64_t> parse_count(std::string_view text);

}  // namespace anisofit
