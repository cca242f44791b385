// The MERL binary reader (io/merl.h) on arbitrary bytes: the three int32 dimensions, then the
// table they size (a small grid, such as 2 x 2 x 4, is a valid file of a few hundred bytes).
#include "fuzz/fuzz_reader.h"
#include "io/merl.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::ReadReport report;
  (void)anisofit::read_merl(path, {}, &report);
})
