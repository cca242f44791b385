// The parameter tables of brdf/params.h: parsing of name=value assignments, refusal of
// impossible values with messages that name the parameter, RGB, psi in degrees, the full
// parameter vector, and the warnings for parameters outside the paper's domain.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "brdf/frame.h"
#include "brdf/model.h"
#include "brdf/params.h"
#include "core/error.h"

namespace anisofit {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

// The message of the Error thrown by params_from_assignments, or "" if it did not throw.
std::string refusal(Lobe lobe, const std::vector<std::string>& assignments) {
  try {
    params_from_assignments(lobe, assignments);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string refusal(const ModelParams& p) {
  try {
    validate(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Property: the table lists the seven parameters of each lobe under docs/models.md's names, in the
// order s1, s2, s3, ks, kd, ka, psi, with their domains and per-channel flags, and the full
// indices of model.h for one channel.
TEST(ParamTable, NamesDomainsAndLayoutFollowModelsMd) {
  const std::vector<std::string> takagi = {"a", "b", "c", "ks", "kd", "ka", "psi"};
  const std::vector<std::string> ohira = {"p", "q", "r", "ks", "kd", "ka", "psi"};
  for (const Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    const std::vector<ParamSpec>& table = param_table(lobe);
    const std::vector<std::string>& names = lobe == Lobe::kTakagi ? takagi : ohira;
    ASSERT_EQ(table.size(), 7u);
    const std::array<int, 7> index = {kIndexS1,       kIndexS2,       kIndexS3, index_ks(1, 0),
                                      index_kd(1, 0), index_ka(1, 0), kIndexPsi};
    const std::array<Domain, 7> domain = {
        Domain::kPositive,    Domain::kPositive, Domain::kPositive, Domain::kNonNegative,
        Domain::kNonNegative, Domain::kAnyReal,  Domain::kAnyReal};
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(table[k].name, names[k]);
      EXPECT_EQ(table[k].full_index, index[k]) << names[k];
      EXPECT_EQ(table[k].domain, domain[k]) << names[k];
      EXPECT_EQ(table[k].per_channel, k >= 3 && k <= 5) << names[k];
      EXPECT_EQ(find_param(lobe, names[k]), &table[k]);
      EXPECT_FALSE(table[k].meaning.empty());
    }
    EXPECT_EQ(table[6].unit, "deg");
    EXPECT_EQ(find_param(lobe, "x"), nullptr);
    EXPECT_EQ(lobe_from_name(lobe_name(lobe)), lobe);
  }
  EXPECT_EQ(find_param(Lobe::kOhira, "a"), nullptr);
  EXPECT_EQ(find_param(Lobe::kTakagi, "p"), nullptr);
  try {
    lobe_from_name("phong");
    ADD_FAILURE() << "lobe_from_name accepted 'phong'";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'phong'"));
    EXPECT_THAT(e.what(), HasSubstr("takagi"));
    EXPECT_THAT(e.what(), HasSubstr("ohira"));
  }
}

// Property: with no assignments the result is the table's defaults, one channel, and it is
// valid; given values replace exactly the named parameters.
TEST(ParamsFromAssignments, DefaultsAndSingleValues) {
  for (const Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    const ModelParams p = params_from_assignments(lobe, {});
    EXPECT_EQ(p.lobe, lobe);
    EXPECT_EQ(p.channels, 1);
    for (const ParamSpec& spec : param_table(lobe)) {
      EXPECT_EQ(p.get(spec.name), spec.default_value) << spec.name;
    }
    EXPECT_EQ(refusal(p), "");
  }
  const ModelParams t = params_from_assignments(
      Lobe::kTakagi, {"a=0.05", "b=0.25", "c=2", "ks=0.7", "kd=0.2", "ka=-0.01"});
  EXPECT_EQ(t.s1, 0.05);
  EXPECT_EQ(t.s2, 0.25);
  EXPECT_EQ(t.s3, 2.0);
  EXPECT_EQ(t.ks[0], 0.7);
  EXPECT_EQ(t.kd[0], 0.2);
  EXPECT_EQ(t.ka[0], -0.01);  // ka is any real (a scene hack, not a BRDF term)
  EXPECT_EQ(t.psi, 0.0);
  const ModelParams o = params_from_assignments(Lobe::kOhira, {"p=0.1", "q=0.4", "r=3", "ks=1e-3"});
  EXPECT_EQ(o.s1, 0.1);
  EXPECT_EQ(o.s2, 0.4);
  EXPECT_EQ(o.s3, 3.0);
  EXPECT_EQ(o.ks[0], 1e-3);
}

// Property: impossible semi-axes (<= 0, NaN, +-inf) are refused, and the message names the
// parameter and its value.
TEST(ParamsFromAssignments, RefusesImpossibleSemiAxes) {
  const struct {
    Lobe lobe;
    std::string assignment, name, value_text;
  } cases[] = {
      {Lobe::kTakagi, "a=0", "'a'", "0"},      {Lobe::kTakagi, "a=-0.1", "'a'", "-0.1"},
      {Lobe::kTakagi, "b=-1", "'b'", "-1"},    {Lobe::kTakagi, "c=0", "'c'", "0"},
      {Lobe::kTakagi, "a=nan", "'a'", "nan"},  {Lobe::kTakagi, "b=inf", "'b'", "inf"},
      {Lobe::kTakagi, "c=-inf", "'c'", "inf"}, {Lobe::kOhira, "p=0", "'p'", "0"},
      {Lobe::kOhira, "q=-2", "'q'", "-2"},     {Lobe::kOhira, "r=nan", "'r'", "nan"},
      {Lobe::kTakagi, "a=-0", "'a'", "0"},
  };
  for (const auto& c : cases) {
    const std::string message = refusal(c.lobe, {c.assignment});
    EXPECT_THAT(message, HasSubstr("parameter " + c.name)) << c.assignment;
    EXPECT_THAT(message, HasSubstr(c.value_text)) << c.assignment;
  }
  EXPECT_THAT(refusal(Lobe::kTakagi, {"a=0"}), HasSubstr("must be > 0"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"a=nan"}), HasSubstr("must be finite"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"b=inf"}), HasSubstr("must be finite"));
  // Positive values outside the range of docs/models.md ("Parameter ranges") are refused
  // (ParamRange below); the edges of the range are legitimate.
  EXPECT_EQ(refusal(Lobe::kTakagi, {"a=1e-307", "b=1e-307", "c=1e-307", "ks=1e300"}), "");
  // Beyond the range of double: refused, naming the parameter and the text.
  EXPECT_THAT(refusal(Lobe::kTakagi, {"c=1e999"}), HasSubstr("parameter 'c'"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"c=1e999"}), HasSubstr("'1e999'"));
}

// Property: a model outside the range that a double evaluates to full precision is refused
// (docs/models.md, "Parameter ranges"), the message naming the parameter, ratio or product,
// its value and the range; the edges of the range are accepted. Semi-axes in [1e-307, 1e307],
// shape ratios a/c, b/c (p/r, q/r) in [1e-50, 1e50], ks*c, kd and |ka| at most 1e300.
TEST(ParamRange, RefusesModelsOutsideTheRangeNamingParameterAndRange) {
  const struct {
    Lobe lobe;
    std::vector<std::string> assignments;
    std::string expected;
  } refused[] = {
      {Lobe::kTakagi, {"a=1e308", "b=1e308", "c=1e308"}, "parameter 'a' must be within [1e-307, "},
      {Lobe::kTakagi, {"a=1e-308", "b=1e-308", "c=1e-308"}, "parameter 'a' must be within"},
      {Lobe::kOhira, {"p=1", "q=1", "r=5e-324"}, "parameter 'r' must be within [1e-307, 1e+307]"},
      {Lobe::kTakagi, {"a=1e-60"}, "the shape ratio a/c = 1e-60 must be within [1e-50, 1e+50]"},
      {Lobe::kTakagi, {"a=1e139", "b=1e200", "c=1e140"}, "the shape ratio b/c = 1e+60"},
      {Lobe::kOhira, {"q=1e-300"}, "the shape ratio q/r"},
      {Lobe::kTakagi, {"ks=1e301"}, "ks times c (1e+301 x 1) must be at most 1e+300"},
      {Lobe::kOhira, {"r=1e200", "p=1e199", "q=1e199", "ks=1e150"}, "ks times r"},
      {Lobe::kTakagi, {"ks=1,1e301,1"}, "ks (channel 1) times c"},
      {Lobe::kTakagi, {"kd=2e300"}, "parameter 'kd' must be within [0, 1e+300], got 2e+300"},
      {Lobe::kTakagi, {"ka=-2e300"}, "parameter 'ka' must be within [-1e+300, 1e+300]"},
  };
  for (const auto& c : refused) {
    const std::string message = refusal(c.lobe, c.assignments);
    EXPECT_THAT(message, HasSubstr(c.expected)) << c.assignments.front();
    EXPECT_THAT(message, HasSubstr("Parameter ranges")) << c.assignments.front();
  }
  // Edges of the range, and the extreme gauges a fit produces (c = 1e100; ks = 1e300 with c
  // near 1e-300), are accepted.
  EXPECT_EQ(refusal(Lobe::kTakagi, {"a=1e-50", "b=1e50", "c=1"}), "");
  EXPECT_EQ(refusal(Lobe::kTakagi, {"a=5e98", "b=2.5e99", "c=1e100", "ks=9e-101"}), "");
  EXPECT_EQ(refusal(Lobe::kTakagi, {"a=4.6e-302", "b=2.3e-301", "c=9.1e-301", "ks=1e300"}), "");
  EXPECT_EQ(refusal(Lobe::kOhira, {"p=1e306", "q=2e306", "r=1e307", "ks=1e-7"}), "");
  EXPECT_EQ(refusal(Lobe::kTakagi, {"ks=1e300", "kd=1e300", "ka=-1e300"}), "");
  // validate() is the one check: a ModelParams made in code is held to the same range.
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.s1 = 1e-80;
  EXPECT_THAT(refusal(p), HasSubstr("the shape ratio a/c"));
}

// Property: a model with huge or tiny semi-axes inside the range evaluates to its exact
// value, not to an overflow or a rounded subnormal. At H = N the lobe is 2c: a = b = c = 1e150
// and 1e160 (whose squares (h/c)^2 were subnormal, giving 2.0000223e160) and 1e300 give
// 2c to a few ulps, and the same ratios at c = 1e-300 give 2e-300.
TEST(ParamRange, HugeAndTinySemiAxesEvaluateExactly) {
  const Vec3<double> l = direction_from_degrees(30.0, 0.0);
  const Vec3<double> v = direction_from_degrees(30.0, 180.0);
  for (const char* c : {"1e150", "1e160", "1e300", "1e-300"}) {
    const double value = std::stod(c);
    for (const Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
      const bool t = lobe == Lobe::kTakagi;
      const ModelParams p = params_from_assignments(
          lobe, {std::string(t ? "a=" : "p=") + c, std::string(t ? "b=" : "q=") + c,
                 std::string(t ? "c=" : "r=") + c, "ks=1e-7"});
      const double expected = 2.0 * value * 1e-7;  // the peak: V is the mirror of L
      EXPECT_NEAR(intensity(p, l, v)[0], expected, 4e-16 * expected) << c;
    }
  }
}

// Property: negative or non-finite coefficients are refused (ks, kd >= 0; ka and psi any
// finite real), naming the parameter, and for RGB the channel.
TEST(ParamsFromAssignments, RefusesImpossibleCoefficients) {
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ks=-1"}), HasSubstr("parameter 'ks' must be >= 0, got -1"));
  EXPECT_THAT(refusal(Lobe::kOhira, {"kd=-0.5"}),
              HasSubstr("parameter 'kd' must be >= 0, got -0.5"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ka=nan"}), HasSubstr("parameter 'ka' must be finite"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"psi=inf"}), HasSubstr("parameter 'psi' must be finite"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ks=1,-1,1"}),
              HasSubstr("parameter 'ks' (channel 1) must be >= 0, got -1"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ks=1,1,1", "kd=0,0,nan"}),
              HasSubstr("parameter 'kd' (channel 2) must be finite"));
  EXPECT_EQ(refusal(Lobe::kTakagi, {"ks=0", "kd=0", "ka=-3", "psi=-720"}), "");
}

// Property: unknown names (including another lobe's names), repeated names, text that is not
// a name=value pair and malformed numbers are refused with a message naming the parameter.
TEST(ParamsFromAssignments, RefusesUnknownRepeatedAndMalformed) {
  EXPECT_THAT(refusal(Lobe::kTakagi, {"x=1"}), HasSubstr("unknown parameter 'x'"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"x=1"}), HasSubstr("a b c ks kd ka psi"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"p=1"}), HasSubstr("unknown parameter 'p' for model takagi"));
  EXPECT_THAT(refusal(Lobe::kOhira, {"a=1"}), HasSubstr("unknown parameter 'a' for model ohira"));
  EXPECT_THAT(refusal(Lobe::kOhira, {"a=1"}), HasSubstr("p q r ks kd ka psi"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"A=1"}), HasSubstr("unknown parameter 'A'"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"a=0.1", "b=0.2", "a=0.3"}),
              HasSubstr("parameter 'a' given twice"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ks=1", "ks=1,2,3"}),
              HasSubstr("parameter 'ks' given twice"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"a0.1"}), HasSubstr("parameter 'a0.1': expected name=value"));
  const struct {
    std::string assignment, quoted_value;
  } malformed[] = {
      {"a=", "''"},         {"a=abc", "'abc'"},   {"a=0.1x", "'0.1x'"}, {"a= 0.1", "' 0.1'"},
      {"a=0.1 ", "'0.1 '"}, {"a==0.1", "'=0.1'"}, {"a=0,1", "'0,1'"},   {"b=0x10", "'0x10'"},
      {"ks=1,,1", "''"},    {"ks=1,2,", "''"},    {"c=1e", "'1e'"},     {"psi=--1", "'--1'"},
  };
  for (const auto& m : malformed) {
    const std::string name = m.assignment.substr(0, m.assignment.find('='));
    const std::string message = refusal(Lobe::kTakagi, {m.assignment});
    EXPECT_THAT(message, HasSubstr("parameter '" + name + "'")) << m.assignment;
    if (m.assignment != "a=0,1") {
      EXPECT_THAT(message, HasSubstr(m.quoted_value + " is not a number")) << m.assignment;
    }
  }
}

// Property: per-channel parameters take one value or three (r,g,b); shape parameters exactly
// one. Other counts are refused with the parameter named and the count given.
TEST(ParamsFromAssignments, RefusesWrongChannelCounts) {
  EXPECT_THAT(refusal(Lobe::kTakagi, {"ks=1,2"}),
              HasSubstr("parameter 'ks': expected 1 or 3 values (r,g,b), got 2"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"kd=0.1,0.2,0.3,0.4"}),
              HasSubstr("parameter 'kd': expected 1 or 3 values (r,g,b), got 4"));
  EXPECT_THAT(refusal(Lobe::kOhira, {"ka=0,0"}),
              HasSubstr("parameter 'ka': expected 1 or 3 values (r,g,b), got 2"));
  EXPECT_THAT(refusal(Lobe::kTakagi, {"a=0.1,0.1,0.1"}),
              HasSubstr("parameter 'a': expected a single value, got 3"));
  EXPECT_THAT(refusal(Lobe::kOhira, {"psi=10,20,30"}),
              HasSubstr("parameter 'psi': expected a single value, got 3"));
  ModelParams two = ModelParams::defaults(Lobe::kTakagi);
  two.channels = 2;
  EXPECT_THAT(refusal(two), HasSubstr("channel count must be 1 or 3, got 2"));
}

// Property: one per-channel parameter with three values makes the model RGB; single values of
// the other per-channel parameters are shared by every channel; the full vector follows
// model.h's layout; intensity() gives each channel's I = ka + kd cos(theta_i) + ks lobe.
TEST(ParamsFromAssignments, ParsesRgb) {
  const ModelParams p = params_from_assignments(
      Lobe::kTakagi, {"a=0.1", "b=0.3", "c=1", "ks=0.9,0.6,0.3", "kd=0.05", "ka=0,0.01,0.02"});
  ASSERT_EQ(p.channels, 3);
  const std::array<double, 3> ks = {0.9, 0.6, 0.3}, ka = {0.0, 0.01, 0.02};
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(p.ks[ch], ks[ch]);
    EXPECT_EQ(p.kd[ch], 0.05);
    EXPECT_EQ(p.ka[ch], ka[ch]);
    EXPECT_EQ(p.get("ks", ch), ks[ch]);
  }
  const std::vector<double> x = p.full_vector();
  ASSERT_EQ(x.size(), static_cast<size_t>(num_full_params(3)));
  EXPECT_EQ(x[kIndexS1], 0.1);
  EXPECT_EQ(x[kIndexS2], 0.3);
  EXPECT_EQ(x[kIndexS3], 1.0);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(x[index_ks(3, ch)], ks[ch]);
    EXPECT_EQ(x[index_kd(3, ch)], 0.05);
    EXPECT_EQ(x[index_ka(3, ch)], ka[ch]);
  }
  const ModelParams back = ModelParams::from_full_vector(Lobe::kTakagi, 3, x.data());
  EXPECT_EQ(back.full_vector(), x);

  const Vec3<double> l = direction_from_degrees(30.0, 10.0),
                     v = direction_from_degrees(40.0, 200.0);
  const std::array<double, kMaxChannels> rgb = intensity(p, l, v);
  const double lobe = takagi_lobe(half_vector(l, v), 0.1, 0.3, 1.0, 1.0, 0.0);
  ASSERT_GT(lobe, 0.0);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(rgb[ch], ka[ch] + 0.05 * l.z() + ks[ch] * lobe, 1e-14) << ch;
  }
  // Single values everywhere: one channel.
  EXPECT_EQ(params_from_assignments(Lobe::kOhira, {"ks=0.5", "kd=0.1"}).channels, 1);
}

// Property: psi is given and reported in degrees and stored in radians, and survives the round
// trip through the full vector (where it is in radians, as model.h says).
TEST(ParamsFromAssignments, PsiInDegreesRoundTrip) {
  for (const double deg : {-179.5, -90.0, -30.0, 0.0, 12.5, 45.0, 90.0, 135.0, 180.0}) {
    for (const Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
      char text[64];
      std::snprintf(text, sizeof text, "psi=%.17g", deg);
      const ModelParams p = params_from_assignments(lobe, {text});
      EXPECT_NEAR(p.psi, deg * kPi / 180.0, 1e-15) << deg;
      EXPECT_NEAR(p.get("psi"), deg, 1e-12) << deg;
      const std::vector<double> x = p.full_vector();
      EXPECT_EQ(x[kIndexPsi], p.psi);
      const ModelParams back = ModelParams::from_full_vector(lobe, 1, x.data());
      EXPECT_NEAR(back.get("psi"), deg, 1e-12) << deg;
      ModelParams q = ModelParams::defaults(lobe);
      q.set("psi", 0, deg);
      EXPECT_EQ(q.psi, p.psi);
    }
  }
  // psi = 30 deg turns the scratches: model T with psi = 30 and a light at azimuth 30 equals
  // psi = 0 with the light at azimuth 0 (a degrees/radians mix-up fails this).
  const ModelParams turned = params_from_assignments(Lobe::kTakagi, {"psi=30"});
  const ModelParams plain = params_from_assignments(Lobe::kTakagi, {});
  const double i_turned =
      intensity(turned, direction_from_degrees(60.0, 30.0), direction_from_degrees(50.0, 170.0))[0];
  const double i_plain =
      intensity(plain, direction_from_degrees(60.0, 0.0), direction_from_degrees(50.0, 140.0))[0];
  EXPECT_NEAR(i_turned, i_plain, 1e-12 * i_plain);
}

// Property: domain_warnings describes, in words naming the parameters, each way the
// parameters leave the paper's domain (T: 0 < a <= b <= c; O: p != q, p < r, q < r), and is
// empty inside it. These are warnings, not refusals: validate accepts the parameters.
TEST(DomainWarnings, NameEachViolation) {
  const auto warnings = [](Lobe lobe, const std::vector<std::string>& a) {
    return domain_warnings(params_from_assignments(lobe, a));
  };
  EXPECT_THAT(warnings(Lobe::kTakagi, {"a=0.1", "b=0.3", "c=1"}), IsEmpty());
  EXPECT_THAT(warnings(Lobe::kTakagi, {"a=0.3", "b=0.3", "c=0.3"}), IsEmpty());  // boundary
  {
    const std::vector<std::string> w = warnings(Lobe::kTakagi, {"a=0.5", "b=0.3", "c=1"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_THAT(w[0], HasSubstr("a > b"));
    EXPECT_THAT(w[0], HasSubstr("psi + 90"));  // says how to get back into the domain
  }
  {
    const std::vector<std::string> w = warnings(Lobe::kTakagi, {"a=0.1", "b=2", "c=1"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_THAT(w[0], HasSubstr("b > c"));
  }
  {
    const std::vector<std::string> w = warnings(Lobe::kTakagi, {"a=3", "b=2", "c=1"});
    ASSERT_EQ(w.size(), 3u);
    EXPECT_THAT(w[0], HasSubstr("a > b"));
    EXPECT_THAT(w[1], HasSubstr("b > c"));
    EXPECT_THAT(w[2], HasSubstr("a > c"));
  }
  EXPECT_THAT(warnings(Lobe::kOhira, {"p=0.1", "q=0.3", "r=1"}), IsEmpty());
  EXPECT_THAT(warnings(Lobe::kOhira, {"p=0.3", "q=0.1", "r=1"}), IsEmpty());  // p > q is fine
  {
    const std::vector<std::string> w = warnings(Lobe::kOhira, {"p=0.2", "q=0.2", "r=1"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_THAT(w[0], HasSubstr("p = q"));
  }
  {
    const std::vector<std::string> w = warnings(Lobe::kOhira, {"p=1", "q=0.2", "r=1"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_THAT(w[0], HasSubstr("p >= r"));
  }
  {
    const std::vector<std::string> w = warnings(Lobe::kOhira, {"p=0.1", "q=2", "r=1"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_THAT(w[0], HasSubstr("q >= r"));
  }
  // Outside the domain is still valid.
  EXPECT_EQ(refusal(Lobe::kTakagi, {"a=3", "b=2", "c=1"}), "");
}

// The one check of a value an output stores (require_representable): a finite value within
// the limit passes; beyond it, or not finite, the sentence names the value, the output's limit
// and the model's largest term (of |ka|, kd, 2 ks c), as validate() names its ranges.
TEST(Representable, RefusesAValueBeyondTheOutputNamingTheTerm) {
  const auto message = [](const ModelParams& p, double value, double limit) {
    try {
      require_representable(p, value, "the model's BRDF", " at theta_i = 80 deg", limit,
                            "a 32-bit float");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const ModelParams big = params_from_assignments(Lobe::kTakagi, {"ks=1e300", "kd=5"});
  EXPECT_EQ(message(big, 3e38, 3.4e38), "");
  EXPECT_EQ(message(big, -3e38, 3.4e38), "");
  EXPECT_EQ(message(big, 1e39, 3.4e38),
            "the model's BRDF at theta_i = 80 deg is 1e+39, more than a 32-bit float holds "
            "(3.4e+38): ks times c (1e+300 x 1) is too large");
  EXPECT_EQ(message(big, std::numeric_limits<double>::infinity(), 3.4e38),
            "the model's BRDF is not a finite number at theta_i = 80 deg: ks times c (1e+300 x 1) "
            "is too large");
  EXPECT_THAT(message(big, std::nan(""), 3.4e38), HasSubstr("is not a finite number"));
  // The term is the largest of the bound's: kd, ka (by magnitude), per channel for RGB.
  EXPECT_EQ(largest_term(params_from_assignments(Lobe::kTakagi, {"kd=1e300"})), "kd (1e+300)");
  EXPECT_EQ(largest_term(params_from_assignments(Lobe::kOhira, {"ka=-1e300", "ks=2"})),
            "ka (-1e+300)");
  EXPECT_EQ(largest_term(params_from_assignments(Lobe::kOhira, {"ks=1,1e200,1", "r=2"})),
            "ks (channel 1) times r (1e+200 x 2)");
}

}  // namespace
}  // namespace anisofit
