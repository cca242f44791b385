// core/: number formatting, parsing and angle wrapping, the one home of each convention.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/format.h"
#include "core/parse.h"

namespace anisofit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// format_exact is the shortest text that reads back to the same double.
TEST(CoreFormat, ExactRoundTrips) {
  for (double v : {0.1, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, -2.5, 0.0, 123456789.125}) {
    const std::string text = format_exact(v);
    const std::optional<double> back = parse_finite(text);
    ASSERT_TRUE(back.has_value()) << text;
    EXPECT_EQ(*back, v) << text;
  }
  EXPECT_EQ(format_exact(0.1), "0.1");
}

TEST(CoreFormat, SignificantDigitsFixedAndPercent) {
  EXPECT_EQ(format_sig(0.0500412, 4), "0.05004");
  EXPECT_EQ(format_sig(12345678.0, 3), "1.23e+07");
  EXPECT_EQ(format_fixed(12.5, 2), "12.50");
  EXPECT_EQ(format_percent(0.034), "3.4%");
  EXPECT_EQ(format_percent(0.1234), "12%");
  EXPECT_EQ(format_percent(0.00123), "0.12%");
}

// Non-finite values are spelled, or replaced by the word the caller asks for.
// Rounded to what a reader needs: two significant digits, powers of ten spelled with
// superscripts, the rounding carried into the exponent, an optional sign.
TEST(CoreFormat, RoundedForReaders) {
  EXPECT_EQ(format_rounded(10976440.8), "1.1×10⁷");
  EXPECT_EQ(format_rounded(10976440.8, true), "+1.1×10⁷");
  EXPECT_EQ(format_rounded(-4630.0), "-4.6×10³");
  EXPECT_EQ(format_rounded(9.96e6), "1.0×10⁷");
  EXPECT_EQ(format_rounded(8.2, true), "+8.2");
  EXPECT_EQ(format_rounded(0.8), "0.8");
  EXPECT_EQ(format_rounded(150.4), "150");
  EXPECT_EQ(format_rounded(0.0, true), "0");
  EXPECT_EQ(format_rounded(1e12), "1.0×10¹²");
  EXPECT_EQ(format_rounded(std::nan(""), false, "n/a"), "n/a");
}

TEST(CoreFormat, NonFiniteIsSpelledOrReplaced) {
  EXPECT_EQ(format_sig(kInf), "inf");
  EXPECT_EQ(format_sig(-kInf), "-inf");
  EXPECT_EQ(format_sig(kNaN), "nan");
  EXPECT_EQ(format_sig(kNaN, 4, "n/a"), "n/a");
  EXPECT_EQ(format_percent(kInf, "n/a"), "n/a");
}

TEST(CoreParse, WholeTextFiniteNumbersOnly) {
  EXPECT_EQ(parse_finite("2.5").value(), 2.5);
  EXPECT_EQ(parse_finite("+1e3").value(), 1000.0);
  EXPECT_FALSE(parse_finite(""));
  EXPECT_FALSE(parse_finite("1.5x"));
  EXPECT_FALSE(parse_finite(" 1"));
  EXPECT_FALSE(parse_finite("+-1"));
  EXPECT_FALSE(parse_finite("inf"));
  EXPECT_FALSE(parse_finite("nan"));
  EXPECT_FALSE(parse_finite("1e400"));  // beyond a double
  double v = 0.0;
  const char* big = "1e400";
  EXPECT_EQ(parse_double(big, big + 5, &v), std::errc::result_out_of_range);
}

// The plain decimals parse_double reads without std::from_chars ("45.25", "-0.0026") give the
// same double, bit for bit, and everything else (exponents, 17 digits, "1.", ".5", signs)
// the same result and error as std::from_chars behind an optional '+'.
TEST(CoreParse, SameDoublesAsFromChars) {
  const auto reference = [](const std::string& s, double* v) {
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') {
      ++b;
      if (b == e || *b == '-' || *b == '+') return std::errc::invalid_argument;
    }
    const auto [ptr, ec] = std::from_chars(b, e, *v);
    if (ec != std::errc()) return ec;
    return ptr == e ? std::errc() : std::errc::invalid_argument;
  };
  const auto expect_same = [&](const std::string& s) {
    double want = 0.0, got = 0.0;
    const std::errc want_ec = reference(s, &want);
    const std::errc got_ec = parse_double(s.data(), s.data() + s.size(), &got);
    ASSERT_EQ(got_ec, want_ec) << "'" << s << "'";
    if (want_ec == std::errc()) {
      EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << "'" << s << "'";
    }
    // The prefix reader takes the whole text exactly when parse_double gives a finite
    // double, with the same bits; followed by a comma, it stops there.
    const bool wanted = want_ec == std::errc() && std::isfinite(want);
    for (const std::string& text : {s, s + ",7"}) {
      double prefix = 0.0;
      const char* end = parse_finite_prefix(text.data(), text.data() + text.size(), &prefix);
      EXPECT_EQ(end == text.data() + s.size(), wanted) << "'" << text << "'";
      if (wanted && end == text.data() + s.size()) {
        EXPECT_EQ(std::memcmp(&prefix, &want, sizeof want), 0) << "'" << s << "'";
      }
    }
  };
  // Texts separated by '|', the empty text included (the final one).
  const std::string texts =
      "0|-0|+0|-0.0|180|45.25|+1|-1|+-1|-+1|--1|1.|.5|-.5|+.5|00.5|0.1|"
      "0.30000000000000004|9007199254740992|9007199254740993|4503599627370497.5|"
      "1234567890123456789|12345678901234567890|0.000000000000000000001|"
      "0.0000000000000000000001|1.0000000000000000000001|0.002605444217303537|"
      "1.0252975946044656|1e-400|-1e-400|2e-324|3e-324|1e-320|0e999|0.0e-999|"
      "1.7976931348623157e308|1.8e308|-1.8e308|1e999|1e5|1E5|nan|-inf|infinity|0x10|"
      "1_0|1.5x|+|-|.|1..2| 1|1 |";
  for (std::size_t from = 0; from <= texts.size();) {
    const std::size_t bar = std::min(texts.find('|', from), texts.size());
    expect_same(texts.substr(from, bar - from));
    from = bar + 1;
  }
  std::mt19937_64 random(7);
  for (int k = 0; k < 20000; ++k) {
    std::string s = random() % 3 == 0 ? "-" : "";
    const int int_digits = static_cast<int>(random() % 12);
    const int frac_digits = static_cast<int>(random() % 24);
    for (int d = 0; d < int_digits; ++d) s += static_cast<char>('0' + random() % 10);
    if (frac_digits > 0) s += '.';
    for (int d = 0; d < frac_digits; ++d) s += static_cast<char>('0' + random() % 10);
    expect_same(s);
    char buf[32];
    const double angle = static_cast<double>(random() % 36001) / 100.0;
    expect_same(std::string(buf, std::to_chars(buf, buf + sizeof buf, angle).ptr));
  }
  // What a writer of shortest round-trip numbers gives, in plain notation: 15 to 17
  // significant digits, from 1e-30 (leading zeros past the 22 digits of Clinger's fast path)
  // to 1e18, and the halfway and near-halfway values next to them.
  std::uniform_real_distribution<double> exponent(-30.0, 18.0);
  for (int k = 0; k < 20000; ++k) {
    const double x = std::pow(10.0, exponent(random));
    for (const double v : {x, std::nextafter(x, 0.0), std::nextafter(x, 1e300)}) {
      char buf[400];
      const auto done = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
      ASSERT_EQ(done.ec, std::errc());
      const std::string text(buf, done.ptr);
      expect_same(text);
      expect_same("-" + text);
    }
  }
}

TEST(CoreParse, CountsAreNonNegativeIntegers) {
  EXPECT_EQ(parse_count("42").value(), 42u);
  EXPECT_EQ(parse_count("18446744073709551615").value(), 18446744073709551615ull);
  EXPECT_FALSE(parse_count("18446744073709551616"));
  EXPECT_FALSE(parse_count("-1"));
  EXPECT_FALSE(parse_count("1.5"));
  EXPECT_FALSE(parse_count("1e3"));
  EXPECT_FALSE(parse_count(""));
}

TEST(CoreAngles, WrappingConventions) {
  EXPECT_EQ(wrap_degrees_360(-90.0), 270.0);
  EXPECT_EQ(wrap_degrees_360(720.0), 0.0);
  EXPECT_FALSE(std::signbit(wrap_degrees_360(-0.0)));
  EXPECT_EQ(wrap_degrees_180(180.0), 180.0);
  EXPECT_EQ(wrap_degrees_180(-180.0), 180.0);
  EXPECT_EQ(wrap_degrees_180(270.0), -90.0);
  EXPECT_NEAR(wrap_radians_pi(3.0 * kPi), kPi, 1e-12);
  // psi and psi + 180 deg are one scratch line: (-90, 90].
  EXPECT_NEAR(wrap_psi(0.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_psi(-0.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_psi(kPi + 0.1), 0.1, 1e-12);
  EXPECT_EQ(azimuth_difference_deg(350.0, 10.0), 20.0);
  EXPECT_EQ(azimuth_difference_deg(0.0, 180.0), 180.0);
}

// Property: wrap_degrees_180's shortcut within a turn and a half gives bit for bit what
// remainder(deg, 360) (folded into (-180, 180]) gives, at the cases' edges (+-180, +-540 and
// their neighbouring doubles, where the nearest multiple of 360 changes or ties) and at random
// angles inside and beyond them.
TEST(CoreAngles, WrappingTo180IsTheRemainders) {
  auto reference = [](double deg) {
    const double d = std::remainder(deg, 360.0);
    return d <= -180.0 ? d + 360.0 : d;
  };
  auto same = [](double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
  };
  std::vector<double> angles = {0.0,
                                -0.0,
                                360.0,
                                -360.0,
                                720.0,
                                1e300,
                                -1e300,
                                std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN()};
  for (double edge : {180.0, 540.0, 900.0}) {
    for (double sign : {1.0, -1.0}) {
      const double e = sign * edge;
      angles.push_back(e);
      angles.push_back(std::nextafter(e, 0.0));
      angles.push_back(std::nextafter(e, 2.0 * e));
    }
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> near(-600.0, 600.0), far(-1e6, 1e6);
  for (int k = 0; k < 100000; ++k) angles.push_back(k % 2 ? near(rng) : far(rng));
  for (double deg : angles) {
    EXPECT_TRUE(same(wrap_degrees_180(deg), reference(deg)))
        << deg << ": " << wrap_degrees_180(deg) << " against " << reference(deg);
  }
}

}  // namespace
}  // namespace anisofit
