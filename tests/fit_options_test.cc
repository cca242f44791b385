// What a fit's options may ask of the parameters (fit/options.h): a start may name only the
// parameters the chosen member has.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "brdf/family.h"
#include "brdf/params.h"
#include "core/error.h"
#include "fit/options.h"

namespace anisofit {
namespace {

using ::testing::HasSubstr;

bool has(const std::vector<std::string_view>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Property: for every member and every name of either lobe's table, a start name = 0.5 is
// accepted exactly when the member has that parameter (lambert: kd ka; takagi-iso: a c ks kd
// ka; takagi and ohira: their lobe's seven), and a refusal names the parameter, the member
// and the member's parameters. (Before, ohira's table was checked for ohira, and takagi's
// for lambert and takagi-iso, so lambert's psi, ks or a and takagi-iso's b or psi were
// silently ignored.)
TEST(FitOptions, InitNamesTheModelLacksAreRefused) {
  std::vector<std::string> every;
  for (const Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    for (const ParamSpec& spec : param_table(lobe)) {
      if (std::find(every.begin(), every.end(), spec.name) == every.end()) {
        every.emplace_back(spec.name);
      }
    }
  }
  for (const FamilyMember m : kFamily) {
    const std::vector<std::string_view> names = member_param_names(m);
    for (std::string_view n : names) {  // a member's names are its lobe's
      EXPECT_NE(find_param(member_lobe(m), n), nullptr) << member_name(m) << " " << n;
    }
    for (const std::string& name : every) {
      FitOptions o;
      if (has(names, name)) {
        EXPECT_NO_THROW(set_initial_value(name, {0.5}, m, &o)) << member_name(m) << " " << name;
        EXPECT_EQ(o.init.count(name), 1u) << member_name(m) << " " << name;
        continue;
      }
      try {
        set_initial_value(name, {0.5}, m, &o);
        ADD_FAILURE() << member_name(m) << " accepted a start for " << name;
      } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("model " + std::string(member_name(m)) +
                                        " has no parameter '" + name + "'"));
        std::string list;
        for (std::string_view n : names) list += (list.empty() ? "" : " ") + std::string(n);
        EXPECT_THAT(e.what(), HasSubstr("its parameters: " + list));
      }
      EXPECT_TRUE(o.init.empty());
    }
  }
  // The three cases that were ignored, word for word.
  FitOptions o;
  try {
    set_initial_value("psi", {10.0}, FamilyMember::kLambert, &o);
    ADD_FAILURE() << "lambert accepted psi";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "model lambert has no parameter 'psi' (its parameters: kd ka; "
                 "lambert has no specular lobe)");
  }
  EXPECT_THROW(set_initial_value("a", {0.1}, FamilyMember::kOhira, &o), Error);
  EXPECT_THROW(set_initial_value("b", {0.1}, FamilyMember::kTakagiIso, &o), Error);
  // The values: one, or three for a per-channel parameter; finite; positive semi-axes.
  EXPECT_THROW(set_initial_value("a", {0.1, 0.2, 0.3}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("ks", {0.1, 0.2}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("kd", {std::nan("")}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("a", {-0.1}, FamilyMember::kTakagi, &o), Error);
  // Within the ranges of docs/models.md, every channel; psi within a turn.
  EXPECT_THROW(set_initial_value("ks", {0.1, -0.2, 0.3}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("kd", {1e301}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("ka", {-1e301}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("r", {1e308}, FamilyMember::kOhira, &o), Error);
  EXPECT_THROW(set_initial_value("a", {1e-308}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("psi", {1e300}, FamilyMember::kTakagi, &o), Error);
  EXPECT_THROW(set_initial_value("psi", {-360.5}, FamilyMember::kOhira, &o), Error);
  EXPECT_TRUE(o.init.empty());
  EXPECT_NO_THROW(set_initial_value("psi", {-360.0}, FamilyMember::kTakagi, &o));
  EXPECT_NO_THROW(set_initial_value("ka", {-0.5}, FamilyMember::kTakagi, &o));
  o.init.clear();
  EXPECT_NO_THROW(set_initial_value("ks", {0.1, 0.2, 0.3}, FamilyMember::kTakagi, &o));
  EXPECT_EQ(o.init.at("ks"), (std::vector<double>{0.1, 0.2, 0.3}));
}

}  // namespace
}  // namespace anisofit
