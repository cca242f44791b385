// The batch list reader (io/batch_list.h) on arbitrary bytes.
#include "fuzz/fuzz_reader.h"
#include "io/batch_list.h"

ANISOFIT_FUZZ_READER([](const std::string& path) { (void)anisofit::read_batch_list(path); })
