// Load speed and memory of the CSV sample reader.
//
// Writes a sample file of N rows (default 10 million; angles to 0.01 degree, BRDF values
// with full double precision, like an instrument export) to a temporary directory, times
// read_samples_csv on it (wall and CPU time, warm page cache: the file was just written)
// and reports the peak resident set size (getrusage) and the bytes per sample it implies.
// CPU time is split into user and system time: system time is mostly the kernel handing
// the Dataset its new memory. For scale, it then times touching as much new memory on as
// many threads as the reader uses (after the peak RSS is taken): no reader can go below.
//
//   csv_load [ROWS] [--keep]     --keep leaves the file in place and prints its path
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "core/parallel.h"
#include "io/csv.h"
#include "samples/dataset.h"
#include "samples/synthetic.h"

namespace {

struct CpuTimes {
  double user = 0.0, system = 0.0;
};

CpuTimes cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto sec = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return {sec(usage.ru_utime), sec(usage.ru_stime)};
}

// Seconds to touch `bytes` of new memory (advised for huge pages, as the reader's arrays
// are) on `threads` threads; the memory is returned at once. Negative when it cannot be
// mapped.
double first_touch_seconds(std::size_t bytes, int threads) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return -1.0;
#ifdef MADV_HUGEPAGE
  madvise(p, bytes, MADV_HUGEPAGE);
#endif
  char* base = static_cast<char*>(p);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([=] {
      const std::size_t from = bytes / threads * t, to = bytes / threads * (t + 1);
      for (std::size_t at = from; at < to; at += 4096) base[at] = 1;
    });
  }
  for (std::thread& w : workers) w.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  munmap(p, bytes);
  return seconds;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void append(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Streams `rows` rows to `path` through a small buffer, so writing adds little to the RSS.
void write_rows(const std::string& path, long rows) {
  std::ofstream os(path, std::ios::binary);
  std::string out = "# csv_load benchmark samples\ntheta_i,phi_i,theta_o,phi_o,brdf\n";
  anisofit::RandomStream rng(2024);
  for (long i = 0; i < rows; ++i) {
    append(out, std::round(rng.uniform(0.0, 90.0) * 100.0) / 100.0);
    out += ',';
    append(out, std::round(rng.uniform(0.0, 360.0) * 100.0) / 100.0);
    out += ',';
    append(out, std::round(rng.uniform(0.0, 90.0) * 100.0) / 100.0);
    out += ',';
    append(out, std::round(rng.uniform(0.0, 360.0) * 100.0) / 100.0);
    out += ',';
    append(out, rng.uniform() * rng.uniform() * 3.0);
    out += '\n';
    if (out.size() > (1 << 20)) {
      os.write(out.data(), static_cast<std::streamsize>(out.size()));
      out.clear();
    }
  }
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!os) {
    std::cerr << "csv_load: cannot write " << path << "\n";
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  long rows = 10'000'000;
  bool keep = false;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--keep") == 0) {
      keep = true;
    } else {
      rows = std::atol(argv[k]);
    }
  }
  if (rows <= 0) {
    std::cerr << "usage: csv_load [ROWS] [--keep]\n";
    return 2;
  }
  std::string dir = (std::filesystem::temp_directory_path() / "anisofit-csv-load-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("mkdtemp");
    return 1;
  }
  const std::string path = dir + "/samples.csv";
  write_rows(path, rows);
  const double file_mib = static_cast<double>(std::filesystem::file_size(path)) / (1 << 20);
  const double rss_before = peak_rss_mib();

  const CpuTimes cpu_start = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  anisofit::CsvReadReport report;
  const anisofit::Dataset data = anisofit::read_samples_csv(path, &report);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const CpuTimes cpu_end = cpu_seconds();
  const double user = cpu_end.user - cpu_start.user, system = cpu_end.system - cpu_start.system;
  const double cpu = user + system;
  const double rss_peak = peak_rss_mib();
  const int threads = anisofit::hardware_threads();

  const double n = static_cast<double>(data.size());
  const double payload = (13.0 + data.channels) * sizeof(double);  // angles, L, V, H, brdf
  double load[1] = {0.0};
  const bool have_load = getloadavg(load, 1) == 1;
  std::printf("rows                 %zu\n", data.size());
  std::printf("file                 %.1f MiB (%.1f bytes per row)\n", file_mib,
              file_mib * (1 << 20) / n);
  std::printf(
      "read_samples_csv     %.2f s wall, %.2f s CPU (%.1f MiB/s, %.2f M rows/s of wall "
      "time)\n",
      seconds, cpu, file_mib / seconds, n / seconds / 1e6);
  std::printf(
      "CPU time             %.2f s user, %.2f s system; %.2f CPU s per wall s on %d "
      "threads\n",
      user, system, cpu / seconds, threads);
  std::printf("peak RSS             %.1f MiB (before reading: %.1f MiB)\n", rss_peak, rss_before);
  std::printf(
      "bytes per sample     %.1f peak RSS / rows; %.1f added by reading; Dataset "
      "payload %.0f\n",
      rss_peak * (1 << 20) / n, (rss_peak - rss_before) * (1 << 20) / n, payload);
  const double payload_bytes = payload * n;
  const double touch = first_touch_seconds(static_cast<std::size_t>(payload_bytes), threads);
  if (touch > 0.0) {
    std::printf(
        "new memory           %.2f s to touch %.0f MiB (the Dataset's size) on %d threads: "
        "%.0f%% of the reading's wall time\n",
        touch, payload_bytes / (1 << 20), threads, 100.0 * touch / seconds);
  }
  if (have_load) {
    std::printf("load average         %.2f (1 min; on a shared machine wall time depends on it)\n",
                load[0]);
  }
  if (keep) {
    std::printf("file kept            %s\n", path.c_str());
  } else {
    std::filesystem::remove_all(dir);
  }
  return 0;
}
