// The UTIA table reader (io/utia.h) on arbitrary bytes. A table is exactly 248,832 float64
// (1.9 MB), longer than the fuzzer's inputs: what is fuzzed is that every other size is
// refused at once, before anything is allocated or read.
#include "fuzz/fuzz_reader.h"
#include "io/utia.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::ReadReport report;
  (void)anisofit::read_utia_bin(path, anisofit::ValueEncoding::kLinear, {}, &report);
})
