// The MIT .dat reader (io/mit.h) on arbitrary bytes: the 16 int32 header fields, then the
// float32 table the bin counts size.
#include "fuzz/fuzz_reader.h"
#include "io/mit.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::ReadReport report;
  (void)anisofit::read_mit(path, {}, &report);
})
