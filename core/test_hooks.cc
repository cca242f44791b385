#include "core/test_hooks.h"

#include <csignal>
#include <cstdlib>
#include <cstring>

namespace anisofit {

void test_signal_point(const char* step) {
  const char* at = std::getenv("ANISOFIT_TEST_SIGNAL_AT");
  if (at != nullptr && std::strcmp(at, step) == 0) std::raise(SIGINT);
}

}  // namespace anisofit
