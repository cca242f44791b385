// The false-alarm table of docs/stability.md (study/false_alarms.h), over 100 seeds a design:
// every warning that tests the data fires on at most 5 of 100 clean, correctly specified
// default fits, on every design and size of the table (random at 30 to 10^6 samples, grid,
// planes, half/difference, UTIA, four fixed lights, a file with sigma).
#include <gtest/gtest.h>

#include <cstdio>

#include "study/false_alarms.h"

namespace anisofit::study {
namespace {

TEST(FalseAlarmTable, EveryTestOfTheDataIsRareOnCleanFits) {
  std::vector<AlarmCell> cells = alarm_cells();
  count_alarms(&cells, 100, 2);
  std::printf("%s", alarm_table(cells).c_str());
  for (const AlarmCell& cell : cells) {
    EXPECT_EQ(cell.fits, 100) << cell.name;
    for (const std::string& code : alarm_codes()) {
      EXPECT_LE(cell.fired.at(code), 5) << code << " on " << cell.name;
    }
  }
}

// The counting itself, so that the zeros above mean something: on data with 10 % of the
// samples multiplied by 10 (the stability map's "outliers 10%"), heavy_tails is counted on
// nearly every fit, and a code the data cannot raise (light_scale_differs: one light a
// sample) on none.
TEST(FalseAlarmTable, CountsTheCodesAFitGives) {
  std::vector<AlarmCell> cells = alarm_cells();
  cells.resize(4);
  cells.erase(cells.begin(), cells.begin() + 3);  // random, 2000 samples
  cells[0].noise.outlier_fraction = 0.1;
  count_alarms(&cells, 10, 2);
  EXPECT_EQ(cells[0].fits, 10);
  EXPECT_GE(cells[0].fired.at("heavy_tails"), 8);
  EXPECT_EQ(cells[0].fired.at("light_scale_differs"), 0);
}

}  // namespace
}  // namespace anisofit::study
