// One small parallel-for for the whole project: the fitter's passes over the samples, the
// renderer's rows and the benchmarks all use it, so that threads are made once per process
// (a persistent pool) instead of at every pass.
//
//   parallel_for(parts, threads, [&](int part) { ... });
//
// runs fn(0) ... fn(parts - 1), each exactly once, on at most `threads` threads (the caller's
// thread is one of them; threads <= 0 means the hardware's count), and returns when all have
// finished. Parts are handed out in order to whichever thread is free. An exception thrown by a
// part is rethrown in the caller after every started part has finished (the first one thrown;
// parts not yet started are skipped). Calls from inside a part run serially in that thread, so
// nesting cannot deadlock.
#pragma once

#include <cstddef>
#include <functional>

namespace anisofit {

// The number of hardware threads, at least 1.
int hardware_threads();

void parallel_for(int parts, int threads, const std::function<void(int part)>& fn);

// [0, n) in parts of kRangePart elements (the last one shorter; one empty part when n is 0).
// The partition depends on n alone, so sums made per part and added in part order are the
// same whatever the number of threads.
inline constexpr std::size_t kRangePart = 32768;
int range_parts(std::size_t n);

// fn(part, begin, end) for every part of [0, n), on at most `threads` threads (as above).
void parallel_ranges(std::size_t n, int threads,
                     const std::function<void(int part, std::size_t begin, std::size_t end)>& fn);

}  // namespace anisofit
