// The ASTM E1392 text reader (io/astm.h) on arbitrary bytes.
#include "fuzz/fuzz_reader.h"
#include "io/astm.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::ReadReport report;
  (void)anisofit::read_astm(path, {}, &report);
})
