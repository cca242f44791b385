#include "io/utia.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "io/atomic_file.h"
#include "io/exr.h"

namespace anisofit {

static_assert(std::endian::native == std::endian::little,
              "the binary readers assume a little-endian host");

namespace {

const char* kChannelNames[3] = {"R", "G", "B"};

std::string cell_text(int c, int iti, int ipi, int itv, int ipv) {
  return std::string("channel ") + kChannelNames[c] + ", theta_i " +
         format_sig(iti * kUtiaThetaStepDeg) + ", phi_i " + format_sig(ipi * kUtiaPhiStepDeg) +
         ", theta_v " + format_sig(itv * kUtiaThetaStepDeg) + ", phi_v " +
         format_sig(ipv * kUtiaPhiStepDeg) + " deg";
}

}  // namespace

double srgb_decode(double e) {
  const double a = std::fabs(e);
  const double l = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
  return std::copysign(l, e);
}

double srgb_encode(double l) {
  const double a = std::fabs(l);
  const double e = a <= 0.0031308 ? a * 12.92 : 1.055 * std::pow(a, 1.0 / 2.4) - 0.055;
  return std::copysign(e, l);
}

namespace {

// The table's samples, through the domain.
// `where` names the place of table value k in the file.
Dataset dataset_from_table(const std::string& path, const std::vector<double>& table,
                           ValueEncoding encoding, const DomainOptions& domain, ReadReport* report,
                           const std::function<std::string(std::size_t k)>& where) {
  report->records = static_cast<std::size_t>(kUtiaSide) * kUtiaSide;
  Dataset data;
  data.channels = 3;
  data.source = path;
  data.reserve(report->records / std::max<std::size_t>(domain.subsample, 1));
  SampleSink sink(&data, domain, report);
  for (int iti = 0; iti < kUtiaThetaSteps; ++iti) {
    for (int ipi = 0; ipi < kUtiaPhiSteps; ++ipi) {
      for (int itv = 0; itv < kUtiaThetaSteps; ++itv) {
        for (int ipv = 0; ipv < kUtiaPhiSteps; ++ipv) {
          double v[3];
          for (int c = 0; c < 3; ++c) {
            const std::size_t k = utia_index(c, iti, ipi, itv, ipv);
            const double raw = table[k];
            if (!std::isfinite(raw)) {
              throw Error("'" + path + "': " + where(k) + " (" + cell_text(c, iti, ipi, itv, ipv) +
                          ") is not finite");
            }
            v[c] = encoding == ValueEncoding::kSrgb ? srgb_decode(raw) : raw;
          }
          sink.add(iti * kUtiaThetaStepDeg, ipi * kUtiaPhiStepDeg, itv * kUtiaThetaStepDeg,
                   ipv * kUtiaPhiStepDeg, v);
        }
      }
    }
  }
  sink.finish(path);
  if (encoding == ValueEncoding::kSrgb) {
    report->warnings.push_back("'" + path +
                               "': values decoded from the sRGB transfer curve (--encoding srgb)");
  }
  return data;
}

// How much the 48 rows of table rows [first, first + 48) differ from their mean, column by
// column: sqrt(sum of squared deviations / sum of squared means) over every column and channel.
// Non-finite cells are left out (the readers refuse them later, with their place).
double block_spread(const std::vector<double>& table, int first) {
  double dev = 0.0, mean2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int col = 0; col < kUtiaSide; ++col) {
      double sum = 0.0, sum2 = 0.0;
      int n = 0;
      for (int row = first; row < first + kUtiaPhiSteps; ++row) {
        const double x = table[static_cast<std::size_t>(c) * kUtiaSide * kUtiaSide +
                               static_cast<std::size_t>(row) * kUtiaSide + col];
        if (!std::isfinite(x)) continue;
        sum += x, sum2 += x * x, ++n;
      }
      if (n == 0) continue;
      const double mean = sum / n;
      dev += std::max(0.0, sum2 - n * mean * mean);
      mean2 += n * mean * mean;
    }
  }
  return mean2 > 0.0 ? std::sqrt(dev / mean2) : 0.0;
}

}  // namespace

bool is_openexr(const std::string& path) {
  if (file_size(path) < 4) return false;
  unsigned char magic[4];
  read_bytes(path, 0, magic, 4);
  return magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

UtiaRowCheck check_utia_rows(const std::vector<double>& table) {
  UtiaRowCheck out;
  out.first_block_spread = block_spread(table, 0);
  out.last_block_spread = block_spread(table, kUtiaSide - kUtiaPhiSteps);
  // Strictly: two ends that agree alike (both 0, a table of theta alone) decide nothing.
  if (out.first_block_spread < out.last_block_spread / kUtiaRowCheckRatio) {
    out.verdict = UtiaRowCheck::kInOrder;
  } else if (out.last_block_spread < out.first_block_spread / kUtiaRowCheckRatio) {
    out.verdict = UtiaRowCheck::kReversed;
  } else {
    out.verdict = UtiaRowCheck::kUndecided;
  }
  return out;
}

Dataset read_utia_bin(const std::string& path, ValueEncoding encoding, const DomainOptions& domain,
                      ReadReport* report) {
  const std::uint64_t bytes = file_size(path);
  const std::uint64_t expected = kUtiaValues * sizeof(double);
  if (bytes != expected) {
    throw Error("'" + path + "': a UTIA table is " + std::to_string(expected) +
                " bytes (248,832 float64 values, 3 x 288 x 288), this file has " +
                std::to_string(bytes) + (bytes < expected ? " (truncated?)" : ""));
  }
  std::vector<double> table;
  resize_huge(table, kUtiaValues, "the table of '" + path + "'");
  read_bytes(path, 0, table.data(), expected);
  if (check_utia_rows(table).verdict == UtiaRowCheck::kReversed) {
    report->warnings.push_back(
        "'" + path +
        "': the rows of theta_i = 75 deg agree across phi_i as only the rows of theta_i = 0 "
        "should (one light direction): the table looks stored in reverse order of the light "
        "direction; read as the layout says");
  }
  return dataset_from_table(path, table, encoding, domain, report, [](std::size_t k) {
    return "value " + std::to_string(k) + " (byte " + std::to_string(k * sizeof(double)) + ")";
  });
}

Dataset read_utia_exr(const std::string& path, ValueEncoding encoding, const DomainOptions& domain,
                      ReadReport* report) {
  if (!is_openexr(path)) {
    throw Error("'" + path + "': not an OpenEXR image (no EXR magic number in its first 4 bytes)");
  }
  ExrReadOptions need;
  need.width = need.height = kUtiaSide;
  need.grey_as_rgb = false;
  const ExrRgb image = read_exr_rgb(path, need);
  std::vector<double> table;
  resize_huge(table, kUtiaValues, "the table of '" + path + "'");
  // Image row y (top to bottom) holds table row 287 - y: the first light direction at the
  // bottom, as the public UTIA EXR loader and writer store it.
  for (int y = 0; y < kUtiaSide; ++y) {
    for (int x = 0; x < kUtiaSide; ++x) {
      for (int c = 0; c < 3; ++c) {
        table[static_cast<std::size_t>(c) * kUtiaSide * kUtiaSide +
              static_cast<std::size_t>(kUtiaSide - 1 - y) * kUtiaSide + x] =
            image.pixels[3 * (static_cast<std::size_t>(y) * kUtiaSide + x) + c];
      }
    }
  }
  const UtiaRowCheck check = check_utia_rows(table);
  const std::string spreads = "the 48 rows of each end of the image differ by " +
                              format_percent(check.first_block_spread) + " (bottom) and " +
                              format_percent(check.last_block_spread) + " (top)";
  if (check.verdict == UtiaRowCheck::kReversed) {
    // The rows of theta_i = 0 are at the top: the image is stored top-down.
    for (int c = 0; c < 3; ++c) {
      double* plane = table.data() + static_cast<std::size_t>(c) * kUtiaSide * kUtiaSide;
      for (int r = 0; r < kUtiaSide / 2; ++r) {
        std::swap_ranges(plane + std::size_t(r) * kUtiaSide, plane + std::size_t(r + 1) * kUtiaSide,
                         plane + std::size_t(kUtiaSide - 1 - r) * kUtiaSide);
      }
    }
    report->warnings.push_back("'" + path +
                               "': the rows of theta_i = 0 (one light direction, so alike) are "
                               "at the top of the image: read top-down (" +
                               spreads + ")");
  } else if (check.verdict == UtiaRowCheck::kUndecided) {
    report->warnings.push_back(
        "'" + path +
        "': the row order could not be checked from the values (neither end's 48 rows agree "
        "as the rows of theta_i = 0 must: " +
        spreads +
        "); read bottom-up, the first light direction at the bottom, as the public loaders do");
  }
  const bool top_down = check.verdict == UtiaRowCheck::kReversed;
  return dataset_from_table(path, table, encoding, domain, report, [top_down](std::size_t k) {
    const std::size_t plane = std::size_t(kUtiaSide) * kUtiaSide;
    const std::size_t row = (k % plane) / kUtiaSide, x = k % kUtiaSide;
    const std::size_t y = top_down ? row : kUtiaSide - 1 - row;
    return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") of channel " +
           kChannelNames[k / plane];
  });
}

namespace {

void fill_table(const std::string& path, const BrdfTable& brdf, std::vector<double>* table) {
  for (int iti = 0; iti < kUtiaThetaSteps; ++iti) {
    for (int ipi = 0; ipi < kUtiaPhiSteps; ++ipi) {
      for (int itv = 0; itv < kUtiaThetaSteps; ++itv) {
        for (int ipv = 0; ipv < kUtiaPhiSteps; ++ipv) {
          const std::array<double, 3> v = brdf(iti * kUtiaThetaStepDeg, ipi * kUtiaPhiStepDeg,
                                               itv * kUtiaThetaStepDeg, ipv * kUtiaPhiStepDeg);
          for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(v[c])) {
              throw Error("'" + path + "': the BRDF is not finite at " +
                          cell_text(c, iti, ipi, itv, ipv) + "; nothing written");
            }
            (*table)[utia_index(c, iti, ipi, itv, ipv)] = v[c];
          }
        }
      }
    }
  }
}

}  // namespace

void write_utia_bin(const std::string& path, const BrdfTable& brdf) {
  std::vector<double> table(kUtiaValues);
  fill_table(path, brdf, &table);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(table.data()),
              static_cast<std::streamsize>(table.size() * sizeof(double)));
  });
}

void write_utia_exr(const std::string& path, const BrdfTable& brdf) {
  std::vector<double> table(kUtiaValues);
  fill_table(path, brdf, &table);
  std::vector<float> pixels(3ull * kUtiaSide * kUtiaSide);
  for (int y = 0; y < kUtiaSide; ++y) {
    for (int x = 0; x < kUtiaSide; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double v = table[static_cast<std::size_t>(c) * kUtiaSide * kUtiaSide +
                               static_cast<std::size_t>(kUtiaSide - 1 - y) * kUtiaSide + x];
        if (std::fabs(v) > std::numeric_limits<float>::max()) {
          throw Error("'" + path + "': a BRDF value " + format_sig(v) +
                      " does not fit a 32-bit float; nothing written");
        }
        pixels[3 * (static_cast<std::size_t>(y) * kUtiaSide + x) + c] = static_cast<float>(v);
      }
    }
  }
  AtomicPath out(path);
  write_exr_rgb(out.temp_path(), path, kUtiaSide, kUtiaSide, pixels.data());
  out.commit();
}

}  // namespace anisofit
