// Load speed and memory of the CSV sample reader.
//
// For each size (default 10^6 and 10^7 rows) writes a sample file (angles to 0.01 degree,
// BRDF values with full double precision, like an instrument export) to a temporary
// directory, or takes the file given with --file, and times, in the same run (the machine
// may be shared: compare lines of one run, not of two):
//   memcpy        a plain copy of the file's bytes into memory already touched: the floor
//                 of any pass over the text, and the baseline the reader's ratio is to
//   file          read_samples_csv on the file (parsed on every core): wall and CPU time
//                 (user, system), MB/s of the file, peak resident set size (getrusage) and
//                 the bytes per sample it implies
//   1 thread      the same on one thread
//   stream        the same file through a FIFO: the chunked stream read in one thread,
//                 the path of pipes and of standard input from a pipe
// with warm page cache (the file was just written). For scale, it then times touching as
// much new memory as the Dataset on as many threads as the reader uses (after the peak RSS
// is taken): no reader that fills a new Dataset can go below that.
//
//   csv_load [ROWS ...] [--file PATH] [--keep]   --keep leaves the written files in place
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>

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
// all.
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

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The least time of three copies of `text` into a buffer touched before.
double memcpy_seconds(const std::string& text) {
  std::vector<char> to(text.size(), 1);
  double best = 1e30;
  for (int k = 0; k < 3; ++k) {
    const auto start = std::chrono::steady_clock::now();
    std::memcpy(to.data(), text.data(), text.size());
    asm volatile("" : : "r"(to.data()) : "memory");
    best = std::min(best, seconds_since(start));
  }
  return best;
}

struct Timed {
  double wall = 0.0, user = 0.0, system = 0.0;
  std::size_t rows = 0;
  int channels = 1;
};

Timed timed_read(const std::string& path, int threads) {
  Timed t;
  const CpuTimes cpu_start = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  const anisofit::Dataset data = anisofit::read_samples_csv(path, nullptr, threads);
  t.wall = seconds_since(start);
  const CpuTimes cpu_end = cpu_seconds();
  t.user = cpu_end.user - cpu_start.user;
  t.system = cpu_end.system - cpu_start.system;
  t.rows = data.size();
  t.channels = data.channels;
  return t;
}

// The file read as a stream: through a FIFO that a thread of this process writes it to.
Timed timed_stream_read(const std::string& path, const std::string& text) {
  const std::string fifo = path + ".fifo";
  if (::mkfifo(fifo.c_str(), 0600) != 0) {
    std::perror("mkfifo");
    std::exit(1);
  }
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  const Timed t = timed_read(fifo, 0);
  writer.join();
  std::filesystem::remove(fifo);
  return t;
}

void print_read(const char* what, const Timed& t, double mb, double copy) {
  std::printf(
      "%-20s %.3f s wall, %.2f s CPU (%.2f user, %.2f system): %.0f MB/s, %.1f times a "
      "memcpy\n",
      what, t.wall, t.user + t.system, t.user, t.system, mb / t.wall, t.wall / copy);
}

// Times the reader on `path` (whose bytes are `text`) as the header says.
void measure(const std::string& path) {
  // The read on every thread first, so that the peak RSS is its own (the text and the copy
  // below come after it).
  const double rss_before = peak_rss_mib();
  const Timed all = timed_read(path, 0);
  const double rss_peak = peak_rss_mib();
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const double mb = static_cast<double>(text.size()) / 1e6;
  const double copy = memcpy_seconds(text);
  const Timed one = timed_read(path, 1);
  const Timed stream = timed_stream_read(path, text);
  const int threads = anisofit::hardware_threads();
  const double n = static_cast<double>(all.rows);
  const double payload = (13.0 + all.channels) * sizeof(double);  // angles, L, V, H, brdf
  double load[1] = {0.0};
  const bool have_load = getloadavg(load, 1) == 1;
  std::printf("file                 %s: %zu rows, %.1f MB (%.1f bytes per row)\n", path.c_str(),
              all.rows, mb, static_cast<double>(text.size()) / n);
  std::printf("memcpy               %.3f s: %.0f MB/s\n", copy, mb / copy);
  print_read("file, all threads", all, mb, copy);
  print_read("file, 1 thread", one, mb, copy);
  print_read("stream (FIFO)", stream, mb, copy);
  std::printf("peak RSS             %.1f MiB (before reading: %.1f MiB)\n", rss_peak, rss_before);
  std::printf(
      "bytes per sample     %.1f peak RSS / rows; %.1f added by reading; Dataset payload "
      "%.0f\n",
      rss_peak * (1 << 20) / n, (rss_peak - rss_before) * (1 << 20) / n, payload);
  const double payload_bytes = payload * n;
  const double touch = first_touch_seconds(static_cast<std::size_t>(payload_bytes), threads);
  if (touch > 0.0) {
    std::printf(
        "new memory           %.3f s to touch %.0f MB (the Dataset's size) on %d threads: "
        "%.0f%% of the file read's wall time\n",
        touch, payload_bytes / 1e6, threads, 100.0 * touch / all.wall);
  }
  if (have_load) {
    std::printf("load average         %.2f (1 min; on a shared machine wall time depends on it)\n",
                load[0]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes;
  std::string file;
  bool keep = false;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--keep") == 0) {
      keep = true;
    } else if (std::strcmp(argv[k], "--file") == 0 && k + 1 < argc) {
      file = argv[++k];
    } else if (std::atol(argv[k]) > 0) {
      sizes.push_back(std::atol(argv[k]));
    } else {
      std::cerr << "usage: csv_load [ROWS ...] [--file PATH] [--keep]\n";
      return 2;
    }
  }
  if (!file.empty()) {
    measure(file);
    if (sizes.empty()) return 0;
    std::printf("\n");
  }
  if (sizes.empty()) sizes = {1'000'000, 10'000'000};
  std::string dir = (std::filesystem::temp_directory_path() / "anisofit-csv-load-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("mkdtemp");
    return 1;
  }
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const std::string path = dir + "/samples-" + std::to_string(sizes[k]) + ".csv";
    write_rows(path, sizes[k]);
    if (k > 0) std::printf("\n");
    measure(path);
    if (!keep) std::filesystem::remove(path);
  }
  if (keep) {
    std::printf("files kept in        %s\n", dir.c_str());
  } else {
    std::filesystem::remove_all(dir);
  }
  return 0;
}
