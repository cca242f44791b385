// Invariant checks at the layer boundaries: what a caller inside the program must guarantee
// to a layer below (a range of samples within the data, a parameter vector of its
// parametrisation's size, positive finite semi-axes for a lobe), as opposed to what a user's
// input may get wrong, which is an Error (core/error.h) and always checked.
//
// ANISOFIT_DCHECK(condition) is checked where ANISOFIT_CHECKS is 1: in builds without NDEBUG
// and in the sanitizer build (CMakeLists.txt sets it there, so that CI's sanitized pass runs
// every test with the checks on); elsewhere it compiles to nothing and its condition is not
// evaluated. A failed check is a bug of the program: it prints the condition and where it
// failed and aborts.
#pragma once

#include <cstdio>
#include <cstdlib>

#ifndef ANISOFIT_CHECKS
#ifdef NDEBUG
#define ANISOFIT_CHECKS 0
#else
#define ANISOFIT_CHECKS 1
#endif
#endif

namespace anisofit {

[[noreturn]] inline void check_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "anisofit: internal check failed: %s (%s:%d)\n", condition, file, line);
  std::abort();
}

}  // namespace anisofit

#if ANISOFIT_CHECKS
#define ANISOFIT_DCHECK(condition) \
  ((condition) ? static_cast<void>(0) : ::anisofit::check_failed(#condition, __FILE__, __LINE__))
#else
#define ANISOFIT_DCHECK(condition) static_cast<void>(sizeof((condition) ? 1 : 0))
#endif
