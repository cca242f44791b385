// Text to numbers, one way everywhere: the whole text must be the number (no trailing
// characters, no spaces), a leading '+' is accepted, and the result is finite.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <system_error>

namespace anisofit {

// std::from_chars for a double over [begin, end) plus an optional leading '+'. Returns
// std::errc() on success, result_out_of_range for a value beyond a double, and
// invalid_argument when the text is not entirely a number. Used by the CSV reader's hot loop,
// so plain decimals ("45.25") are read by a shortcut that gives the same double.
std::errc parse_double(const char* begin, const char* end, double* out);

// The whole of `text` as a finite double, or nothing.
std::optional<double> parse_finite(std::string_view text);

// The whole of `text` as a non-negative integer that fits in 64 bits, or nothing
// ("-1", "1.5", "1e3" and "" give nothing).
std::optional<std::uint64_t> parse_count(std::string_view text);

}  // namespace anisofit
