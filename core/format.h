// Numbers as text, one way everywhere: the shortest text that reads back to the same double
// ("round trip"), a given number of significant digits, or a percentage. Built on {fmt}.
// Non-finite values are spelled "inf", "-inf" and "nan" unless the caller gives another word
// (`non_finite`, e.g. "n/a" in a report table).
#pragma once

#include <string>
#include <string_view>

namespace anisofit {

// The shortest decimal text that parses back to exactly `v` (e.g. 0.1 -> "0.1").
std::string format_exact(double v);

// `v` with at most `digits` significant digits, %g style ("0.05004", "1.2e+07").
std::string format_sig(double v, int digits = 4, std::string_view non_finite = {});

// `v` with exactly `decimals` digits after the point ("12.50").
std::string format_fixed(double v, int decimals, std::string_view non_finite = {});

// A number as a reader needs it, two significant digits, large ones as a power of ten:
// "0.8", "12", "150", "4.6×10³", "-1.1×10⁷" (UTF-8 superscripts). With `sign`, a positive
// value gets a "+".
std::string format_rounded(double v, bool sign = false, std::string_view non_finite = {});

// A fraction as a percentage with two significant digits, at least the units ("3.4%", "12%").
std::string format_percent(double fraction, std::string_view non_finite = {});

// Text from a file or the command line as it may appear in a message: in single quotes, bytes
// outside printable ASCII as \xNN, quotes and backslashes escaped, at most `max_chars`
// characters of the text, then "..." and the full length in bytes ("'abc...' (1048576 bytes)").
std::string quoted_excerpt(std::string_view text, std::size_t max_chars = 60);

}  // namespace anisofit
