#include "io/utia.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "io/atomic_file.h"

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
              throw Error("'" + path + "': value " + std::to_string(k) + " (byte " +
                          std::to_string(k * sizeof(double)) + ", " +
                          cell_text(c, iti, ipi, itv, ipv) + ") is not finite");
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

void write_utia_bin(const std::string& path, const BrdfTable& brdf) {
  std::vector<double> table(kUtiaValues);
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
            table[utia_index(c, iti, ipi, itv, ipv)] = v[c];
          }
        }
      }
    }
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(table.data()),
              static_cast<std::streamsize>(table.size() * sizeof(double)));
  });
}

}  // namespace anisofit
