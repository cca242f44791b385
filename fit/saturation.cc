#include "fit/saturation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/parallel.h"

namespace anisofit {
namespace {

// The lower end of the values tied with v > 0.
double tie_floor(double v) { return v - std::fabs(v) * kTieTolerance; }

// The largest value of a range and its ties, the usable samples counted.
struct TopCount {
  double top = 0.0;
  std::size_t at_top = 0, usable = 0;
};

// Channel c: the largest usable value and the samples tied with it, in one pass over parts of
// the samples, merged in order (a value more than the tolerance above the running largest
// starts a new one: values tied with the new one cannot have been counted below it). Only
// where enough are tied to be tested, a second pass finds the next distinct value below and
// its ties; clean data never need it.
ChannelSaturation channel_counts(const Dataset& data, int c, int threads) {
  ChannelSaturation s;
  const double* v = data.brdf[c].data();
  const double* lz = data.lz.data();
  const std::size_t n = data.size();
  std::vector<TopCount> parts(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    TopCount t;
    double above = -std::numeric_limits<double>::infinity(), floor = above;
    for (std::size_t i = begin; i < end; ++i) {
      if (!(lz[i] > Dataset::kMinUsableCos)) continue;  // Dataset::usable
      ++t.usable;
      const double x = v[i];
      if (x > above) {
        t.top = x, t.at_top = 1;
        above = x + std::fabs(x) * kTieTolerance, floor = tie_floor(x);
      } else if (x >= floor) {
        ++t.at_top;
      }
    }
    parts[part] = t;
  });
  double top = 0.0;
  for (const TopCount& t : parts) {
    s.usable += t.usable;
    if (t.at_top == 0) continue;
    if (s.at_top == 0 || t.top > top + std::fabs(top) * kTieTolerance) {
      top = t.top, s.at_top = t.at_top;
    } else if (t.top >= tie_floor(top)) {
      s.at_top += t.at_top;
    }
  }
  s.top = top;
  if (!(top > 0.0) || !std::isfinite(top) || s.at_top < kPileUpMin) return s;
  const double top_floor = tie_floor(top);
  double next = 0.0;  // valid once at_next > 0
  for (std::size_t i = 0; i < n; ++i) {
    if (!data.usable(i)) continue;
    const double x = v[i];
    if (x >= top_floor) continue;
    if (s.at_next == 0 || x > next + std::fabs(next) * kTieTolerance) {
      next = x, s.at_next = 1;
    } else if (x >= tie_floor(next)) {
      ++s.at_next;
    }
  }
  return s;
}

}  // namespace

double binomial_upper_tail(std::size_t k, std::size_t n, double p) {
  if (k == 0) return 1.0;
  if (k > n) return 0.0;
  const double nd = static_cast<double>(n);
  // At or below the mean the tail holds the median: at least 1/2, nothing to test.
  if (static_cast<double>(k) <= nd * p) return 1.0;
  // Above the mean the terms fall: summed from k until they no longer add.
  const double lp = std::log(p), lq = std::log1p(-p);
  double tail = 0.0;
  for (std::size_t j = k; j <= n; ++j) {
    const double jd = static_cast<double>(j);
    const double term = std::exp(std::lgamma(nd + 1.0) - std::lgamma(jd + 1.0) -
                                 std::lgamma(nd - jd + 1.0) + jd * lp + (nd - jd) * lq);
    tail += term;
    if (term < 1e-17 * tail) break;
  }
  return std::min(tail, 1.0);
}

Censoring find_saturation(const Dataset& data, const Ceiling& ceiling, int threads,
                          std::vector<ChannelSaturation>* channels) {
  Censoring out;
  if (channels != nullptr) channels->assign(data.channels, ChannelSaturation{});
  if (ceiling.kind == Ceiling::Kind::kNone) return out;
  for (int c = 0; c < data.channels; ++c) {
    ChannelSaturation s;
    if (ceiling.kind == Ceiling::Kind::kGiven) {
      const double from = tie_floor(ceiling.value);
      for (std::size_t i = 0; i < data.size(); ++i) {
        if (!data.usable(i)) continue;
        ++s.usable;
        s.censored += data.brdf[c][i] >= from;
      }
      if (s.censored > 0) out.from[c] = from, out.ceiling[c] = ceiling.value;
    } else {
      s = channel_counts(data, c, threads);
      if (s.at_top >= kPileUpMin && 2 * s.at_top <= s.usable && s.at_next > 0) {
        s.p_value = binomial_upper_tail(s.at_top, s.at_top + s.at_next, kPileUpNullShare);
        if (s.p_value < kPileUpAlpha) {
          s.censored = s.at_top;
          out.from[c] = tie_floor(s.top), out.ceiling[c] = s.top;
        }
      }
    }
    if (channels != nullptr) (*channels)[c] = s;
  }
  return out;
}

std::vector<Warning> saturation_warnings(const Dataset& data, const Ceiling& ceiling,
                                         const std::vector<ChannelSaturation>& channels) {
  std::vector<Warning> out;
  for (int c = 0; c < static_cast<int>(channels.size()); ++c) {
    const ChannelSaturation& s = channels[c];
    if (s.censored == 0) continue;
    const bool given = ceiling.kind == Ceiling::Kind::kGiven;
    out.push_back(
        Warning(WarningCode::kSaturated,
                {{"count", static_cast<double>(s.censored)},
                 {"share", static_cast<double>(s.censored) / static_cast<double>(s.usable)},
                 {"ceiling", given ? ceiling.value : s.top},
                 {"channel", static_cast<double>(c)},
                 {"channels", static_cast<double>(data.channels)},
                 {"source", std::string(given ? "given" : "detected")}}));
  }
  return out;
}

}  // namespace anisofit
