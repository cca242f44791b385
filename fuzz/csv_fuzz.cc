// The CSV sample reader (io/csv.h) on arbitrary bytes.
#include "fuzz/fuzz_reader.h"
#include "io/csv.h"

ANISOFIT_FUZZ_READER([](const std::string& path) {
  anisofit::CsvReadReport report;
  (void)anisofit::read_samples_csv(path, &report);
})
