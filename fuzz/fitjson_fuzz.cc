// The fit-file reader (export/fitted_model.h: the FIT.json of `fit --json`, or a compare
// report.json, that `export` and `tabulate` start from) on arbitrary bytes.
#include "export/fitted_model.h"
#include "fuzz/fuzz_reader.h"

ANISOFIT_FUZZ_READER([](const std::string& path) { (void)anisofit::read_fitted_model(path); })
