#include "core/format.h"

#include <fmt/format.h>

#include <cmath>

namespace anisofit {

namespace {
std::string spell_non_finite(double v, std::string_view word) {
  return word.empty() ? fmt::format("{}", v) : std::string(word);
}
}  // namespace

std::string format_exact(double v) { return fmt::format("{}", v); }

std::string format_sig(double v, int digits, std::string_view non_finite) {
  if (!std::isfinite(v)) return spell_non_finite(v, non_finite);
  return fmt::format("{:.{}g}", v, digits < 1 ? 1 : digits);
}

std::string format_fixed(double v, int decimals, std::string_view non_finite) {
  if (!std::isfinite(v)) return spell_non_finite(v, non_finite);
  return fmt::format("{:.{}f}", v, decimals < 0 ? 0 : decimals);
}

std::string format_rounded(double v, bool sign, std::string_view non_finite) {
  if (!std::isfinite(v)) return spell_non_finite(v, non_finite);
  const std::string plus = sign && v > 0.0 ? "+" : "";
  if (std::abs(v) < 100.0) return plus + format_sig(v, 2);
  if (std::abs(v) < 1000.0) return plus + format_fixed(v, 0);
  int e = static_cast<int>(std::floor(std::log10(std::abs(v))));
  double m = std::round(v / std::pow(10.0, e) * 10.0) / 10.0;
  if (std::abs(m) >= 10.0) m /= 10.0, ++e;  // 9.96e6 reads 1.0×10⁷, not 10.0×10⁶
  static const char* kDigits[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string power;
  for (char d : std::to_string(e)) power += kDigits[d - '0'];
  return plus + format_fixed(m, 1) + "×10" + power;
}

std::string format_percent(double fraction, std::string_view non_finite) {
  if (!std::isfinite(fraction)) return spell_non_finite(fraction, non_finite);
  const double v = 100.0 * fraction;
  if (std::abs(v) >= 9.95) return fmt::format("{:.0f}%", v);
  if (std::abs(v) >= 0.995) return fmt::format("{:.1f}%", v);
  return fmt::format("{:.2g}%", v);
}

std::string quoted_excerpt(std::string_view text, std::size_t max_chars) {
  std::string out = "'";
  std::size_t shown = 0, i = 0;
  for (; i < text.size() && shown < max_chars; ++i, ++shown) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\\' || c == '\'') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  out += '\'';
  if (i < text.size()) out += fmt::format("... ({} bytes)", text.size());
  return out;
}

}  // namespace anisofit
