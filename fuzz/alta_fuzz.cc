// The ALTA text reader (io/alta.h) on arbitrary bytes.
#include "fuzz/fuzz_reader.h"
#include "io/alta.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::ReadReport report;
  (void)anisofit::read_alta(path, {}, &report);
})
