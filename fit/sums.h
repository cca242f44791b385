// The sums every pass over the samples forms from each row j of the Jacobian and residual r
// (fit/problem.h, accumulate()): J^T J and the meat sum r^2 j j^T as packed lower triangles,
// J^T r and r^T r; and the one dispatch from a run-time number of free variables to the
// compile-time size these sums are unrolled for. The scalar loop (problem.cc) sums doubles, the
// vector pass (vector_pass.cc) sums lanes of four samples, both with TriangleSums.
#pragma once

#include <utility>

#include "fit/problem.h"

namespace anisofit {

// The widest row the fixed-size sums take (every member of the family has at most 10 free
// parameters).
inline constexpr int kMaxFixedSize = 10;

template <class T, int K, bool kMeat>
struct TriangleSums {
  static constexpr int kTriangle = K * (K + 1) / 2;
  T jtj[kTriangle] = {}, meat[kMeat ? kTriangle : 1] = {};
  T jtr[K] = {};

  // Adds row j (K values) with residual r.
  [[gnu::always_inline]] void add(const T* row, const T& r) {
    const T r2 = r * r;
    int t = 0;
    for (int a = 0; a < K; ++a) {
      jtr[a] += row[a] * r;
      for (int b = 0; b <= a; ++b, ++t) {
        const T product = row[a] * row[b];
        jtj[t] += product;
        if constexpr (kMeat) meat[t] += r2 * product;
      }
    }
  }
};

// Unpacks k x k triangles (and J^T r) into acc's symmetric matrices; meat may be null.
inline void store_sums(int k, const double* jtj, const double* jtr, const double* meat,
                       Accumulation* acc) {
  acc->jtj.resize(k, k);
  acc->jtr.resize(k);
  if (meat != nullptr) acc->meat.resize(k, k);
  int t = 0;
  for (int a = 0; a < k; ++a) {
    acc->jtr[a] = jtr[a];
    for (int b = 0; b <= a; ++b, ++t) {
      acc->jtj(a, b) = acc->jtj(b, a) = jtj[t];
      if (meat != nullptr) acc->meat(a, b) = acc->meat(b, a) = meat[t];
    }
  }
}

namespace sums_detail {
template <class F, int... Ks>
bool with_fixed_size(int k, F&& f, std::integer_sequence<int, Ks...>) {
  return ((k == Ks + 1 && (f(std::integral_constant<int, Ks + 1>()), true)) || ...);
}
}  // namespace sums_detail

// Calls f(std::integral_constant<int, k>()) for 1 <= k <= kMaxFixedSize, each size compiled
// once; returns false (and calls nothing) for any other k.
template <class F>
bool with_fixed_size(int k, F&& f) {
  return sums_detail::with_fixed_size(k, std::forward<F>(f),
                                      std::make_integer_sequence<int, kMaxFixedSize>());
}

}  // namespace anisofit
