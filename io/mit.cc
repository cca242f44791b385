#include "io/mit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"

namespace anisofit {

namespace {

std::string field_text(int k) {
  static const char* kNames[kMitHeaderFields] = {
      "theta_in bins",   "theta_out bins", "phi_diff bins", "phi_in bins", "reserved", "reserved",
      "parametrisation", "binning",        "reserved",      "half data",   "channels", "reserved",
      "reserved",        "reserved",       "reserved",      "reserved"};
  return "header field " + std::to_string(k) + " (" + kNames[k] + ", byte " +
         std::to_string(4 * k) + ")";
}

}  // namespace

Dataset read_mit(const std::string& path, const DomainOptions& domain, ReadReport* report) {
  const std::uint64_t bytes = file_size(path);
  const std::uint64_t header_bytes = kMitHeaderFields * sizeof(std::int32_t);
  if (bytes < header_bytes) {
    throw Error("'" + path + "': an MIT .dat file starts with 16 int32 header fields (64 bytes); " +
                "the file has " + std::to_string(bytes) + " bytes");
  }
  std::int32_t h[kMitHeaderFields];
  read_bytes(path, 0, h, sizeof h);
  for (int k = 0; k < 4; ++k) {
    if (h[k] <= 0 || h[k] > 100000) {
      throw Error("'" + path + "': " + field_text(k) + " is " + std::to_string(h[k]) +
                  ", not a positive number of bins: not an MIT .dat file?");
    }
  }
  if (h[6] != 1) {
    throw Error("'" + path + "': " + field_text(6) + " is " + std::to_string(h[6]) +
                "; only 1 (standard: theta_in, theta_out, phi_diff, phi_in) is defined");
  }
  if (h[7] != 0) {
    throw Error("'" + path + "': " + field_text(7) + " is " + std::to_string(h[7]) +
                "; only 0 (uniform bins) is defined");
  }
  if (h[9] != 0 && h[9] != 1) {
    throw Error("'" + path + "': " + field_text(9) + " is " + std::to_string(h[9]) +
                ", not 0 or 1");
  }
  if (h[10] != 1 && h[10] != 3) {
    throw Error("'" + path + "': " + field_text(10) + " is " + std::to_string(h[10]) +
                "; anisofit reads 1 or 3 channels");
  }
  const int n0 = h[0], n1 = h[1], n2 = h[2], n3 = h[3], channels = h[10];
  // The cells the bins ask for, counted only as far as the file could hold them: four counts
  // of up to 100,000 multiply to 10^20, past 2^64 (65536^4 wraps to 0, which would pass for
  // a 64-byte file), and the table is allocated only once its size is the file's.
  const std::uint64_t room = (bytes - header_bytes) / (channels * sizeof(float));
  std::uint64_t cells = 1;
  bool fits = true;
  for (int k = 0; k < 4 && fits; ++k) {
    fits = cells <= room / static_cast<std::uint64_t>(h[k]);
    cells *= fits ? static_cast<std::uint64_t>(h[k]) : 1;
  }
  const std::uint64_t expected = header_bytes + channels * cells * sizeof(float);
  if (!fits || bytes != expected) {
    const double wanted = 64.0 + static_cast<double>(channels) * sizeof(float) * n0 *
                                     static_cast<double>(n1) * n2 * static_cast<double>(n3);
    throw Error("'" + path + "': the header gives " + std::to_string(n0) + " x " +
                std::to_string(n1) + " x " + std::to_string(n2) + " x " + std::to_string(n3) +
                " cells of " + std::to_string(channels) +
                " float32 channels = " + (fits ? std::to_string(expected) : format_sig(wanted, 4)) +
                " bytes, the file has " + std::to_string(bytes) +
                (!fits || bytes < expected ? " (truncated)" : ""));
  }
  std::vector<float> table;
  resize_huge(table, channels * cells, "the table of '" + path + "'");
  read_bytes(path, header_bytes, table.data(), table.size() * sizeof(float));
  report->records = cells;

  const double phi_diff_range = h[9] == 1 ? 180.0 : 360.0;
  Dataset data;
  data.channels = channels;
  data.source = path;
  data.reserve(cells / std::max<std::size_t>(domain.subsample, 1));
  SampleSink sink(&data, domain, report);
  for (int i = 0; i < n0; ++i) {
    const double ti = (i + 0.5) * 90.0 / n0;
    for (int j = 0; j < n1; ++j) {
      const double to = (j + 0.5) * 90.0 / n1;
      for (int k = 0; k < n2; ++k) {
        const double pd = (k + 0.5) * phi_diff_range / n2;
        for (int l = 0; l < n3; ++l) {
          const double pi = (l + 0.5) * 360.0 / n3;
          const std::size_t cell =
              l + static_cast<std::size_t>(n3) * (k + n2 * (j + static_cast<std::size_t>(n1) * i));
          double v[3];
          bool measured = true;
          for (int c = 0; c < channels; ++c) {
            const float raw = table[c * cells + cell];
            if (!std::isfinite(raw)) {
              throw Error("'" + path + "': channel " + std::to_string(c) + " of cell (" +
                          std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                          ", " + std::to_string(l) + ") at byte " +
                          std::to_string(header_bytes + (c * cells + cell) * sizeof(float)) +
                          " is not finite");
            }
            if (raw < 0.0f) measured = false;
            v[c] = raw;
          }
          if (!measured) {
            ++report->unmeasured;
            continue;
          }
          sink.add(ti, pi, to, pi + pd, v);
        }
      }
    }
  }
  sink.finish(path);
  return data;
}

}  // namespace anisofit
