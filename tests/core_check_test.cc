// The invariant check of core/check.h, with the checks on (as in the sanitizer build).
#define ANISOFIT_CHECKS 1
#include <gtest/gtest.h>

#include "core/check.h"

namespace anisofit {
namespace {

int evaluations = 0;
bool counted(bool value) {
  ++evaluations;
  return value;
}

// Property: a check that holds does nothing but evaluate its condition once; one that fails
// stops the program, naming the condition and where it is.
TEST(CheckDeathTest, AFailedCheckAbortsNamingItsConditionAndPlace) {
  evaluations = 0;
  ANISOFIT_DCHECK(counted(true));
  EXPECT_EQ(evaluations, 1);
  const int samples = 3;
  EXPECT_DEATH(ANISOFIT_DCHECK(samples > 4),
               "internal check failed: samples > 4 \\(.*core_check_test.cc:[0-9]+\\)");
}

}  // namespace
}  // namespace anisofit
