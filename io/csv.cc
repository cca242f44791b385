#include "io/csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <optional>
#include <ostream>
#include <string_view>
#include <system_error>

#include "brdf/frame.h"
#include "brdf/units.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/parallel.h"
#include "core/parse.h"
#include "io/atomic_file.h"
#include "io/chunked_input.h"
#include "io/lines.h"
#include "io/sha256.h"

namespace anisofit {
namespace {

constexpr std::size_t kFlushBytes = std::size_t{1} << 20;  // writer buffer

// ---------------------------------------------------------------------------------------
// Lines (read in chunks by io/chunked_input.h).

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

enum class LineKind { kBlank, kComment, kContent };

LineKind classify(std::string_view line) {
  for (char c : line) {
    if (is_blank(c)) continue;
    return c == '#' ? LineKind::kComment : LineKind::kContent;
  }
  return LineKind::kBlank;
}

std::string comment_text(std::string_view line) {
  line = trim(line);
  line.remove_prefix(1);  // '#'
  if (!line.empty() && line.front() == ' ') line.remove_prefix(1);
  return std::string(line);
}

[[noreturn]] void fail(const std::string& path, std::size_t line, std::size_t column,
                       const std::string& message) {
  throw Error(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message);
}

// ---------------------------------------------------------------------------------------
// Columns.

enum Role : std::uint8_t {
  kThetaI,
  kPhiI,
  kThetaO,
  kPhiO,
  kBrdf0,
  kBrdf1,
  kBrdf2,
  kSigma0,
  kSigma1,
  kSigma2,
  kIgnored,
};
constexpr int kValueRoles = kIgnored;

constexpr std::array<const char*, 4> kAngleNames{"theta_i", "phi_i", "theta_o", "phi_o"};
constexpr std::array<const char*, 3> kChannelSuffix{"_r", "_g", "_b"};

struct Layout {
  std::vector<Role> roles;                // per cell
  std::vector<std::string> names;         // per cell, trimmed
  std::array<int, kValueRoles> column{};  // cell index of each role, -1 when absent
  int channels = 0;                       // 0 when there is no BRDF column
  bool has_sigma = false;
  std::vector<std::size_t> cell_start;  // byte column (from 0) of each header cell
};

// What a header name means. One-channel names map onto the channel-0 role; rgb tells
// which family the name belongs to.
struct NameMeaning {
  int role = kIgnored;
  bool rgb = false;
};

NameMeaning meaning_of(std::string_view name) {
  for (int k = 0; k < 4; ++k) {
    if (name == kAngleNames[k]) return {k, false};
  }
  if (name == "brdf") return {kBrdf0, false};
  if (name == "sigma") return {kSigma0, false};
  for (int ch = 0; ch < 3; ++ch) {
    if (name == std::string("brdf") + kChannelSuffix[ch]) return {kBrdf0 + ch, true};
    if (name == std::string("sigma") + kChannelSuffix[ch]) return {kSigma0 + ch, true};
  }
  return {};
}

bool is_annotation_name(std::string_view name) {
  if (name == "intensity" || name == "brdf_model") return true;
  for (const char* suffix : kChannelSuffix) {
    if (name == std::string("intensity") + suffix || name == std::string("brdf_model") + suffix) {
      return true;
    }
  }
  return false;
}

// Warns of the header's ignored columns, the last ignored_at.size() names of
// report->ignored_columns, at byte columns ignored_at (from 1): one warning per column for a
// few, one line with the count for many.
void warn_ignored(const std::string& path, std::size_t line_no,
                  const std::vector<std::size_t>& ignored_at, CsvReadReport* report) {
  constexpr std::size_t kListed = 3;
  const std::vector<std::string>& names = report->ignored_columns;
  const std::size_t first = names.size() - ignored_at.size();
  auto shown = [](const std::string& n) {
    return n.empty() ? std::string("(unnamed)") : quoted_excerpt(n);
  };
  if (ignored_at.size() <= kListed) {
    for (std::size_t k = 0; k < ignored_at.size(); ++k) {
      report->warnings.push_back(
          path + ":" + std::to_string(line_no) + ":" + std::to_string(ignored_at[k]) + ": column " +
          shown(names[first + k]) + " is not a sample column and is ignored");
    }
  } else {
    std::string list;
    for (std::size_t k = 0; k < kListed; ++k) list += shown(names[first + k]) + ", ";
    report->warnings.push_back(path + ":" + std::to_string(line_no) + ":" +
                               std::to_string(ignored_at[0]) + ": " +
                               std::to_string(ignored_at.size()) +
                               " columns are not sample columns and are ignored: " + list + "...");
  }
}

// Checks that the header's columns make a sample file, and sets layout->channels and
// layout->has_sigma: the four angles present, an RGB family (brdf_r, _g, _b or sigma_r, _g,
// _b) complete, BRDF values when require_brdf, sigma with the BRDF's channel count. single
// and rgb_count, for brdf then sigma: the one-channel column given, how many of _r, _g, _b.
void settle_channels(const std::string& path, std::size_t line_no, bool require_brdf,
                     const std::array<bool, 2>& single, const std::array<int, 2>& rgb_count,
                     Layout* layout) {
  std::string header_names;
  for (const std::string& n : layout->names) {
    header_names += (header_names.empty() ? "" : ",") + n;
  }
  header_names = quoted_excerpt(header_names);
  for (int k = 0; k < 4; ++k) {
    if (layout->column[k] == -1) {
      fail(path, line_no, 1,
           std::string("missing column '") + kAngleNames[k] + "' (header: " + header_names + ")");
    }
  }
  for (int family = 0; family < 2; ++family) {
    if (rgb_count[family] > 0 && rgb_count[family] < 3) {
      const int first = family == 0 ? kBrdf0 : kSigma0;
      const char* base = family == 0 ? "brdf" : "sigma";
      for (int ch = 0; ch < 3; ++ch) {
        if (layout->column[first + ch] == -1) {
          fail(path, line_no, 1,
               std::string("missing column '") + base + kChannelSuffix[ch] + "': RGB " + base +
                   " needs " + base + "_r, " + base + "_g and " + base + "_b");
        }
      }
    }
  }
  layout->channels = single[0] ? 1 : rgb_count[0] == 3 ? 3 : 0;
  const int sigma_channels = single[1] ? 1 : rgb_count[1] == 3 ? 3 : 0;
  const std::size_t sigma_col =
      sigma_channels > 0 ? layout->cell_start[layout->column[kSigma0]] + 1 : 0;
  if (layout->channels == 0) {
    if (require_brdf) {
      fail(path, line_no, 1,
           "missing column 'brdf' (or brdf_r, brdf_g, brdf_b) (header: " + header_names + ")");
    }
    if (sigma_channels > 0) fail(path, line_no, sigma_col, "a sigma column without brdf values");
  } else if (sigma_channels > 0 && sigma_channels != layout->channels) {
    fail(path, line_no, sigma_col,
         layout->channels == 3
             ? "RGB brdf values need sigma_r, sigma_g and sigma_b, not a single sigma"
             : "one-channel brdf values need a single 'sigma' column, not sigma_r/g/b");
  }
  layout->has_sigma = sigma_channels > 0;
}

// Parses and checks the header. require_brdf: the reader needs values, the annotator not.
Layout parse_header(std::string_view line, const std::string& path, std::size_t line_no,
                    bool require_brdf, bool annotating, CsvReadReport* report) {
  Layout layout;
  layout.column.fill(-1);
  std::array<bool, 2> single{false, false};  // brdf, sigma given as one channel
  std::array<int, 2> rgb_count{0, 0};        // how many of _r, _g, _b given
  std::vector<std::size_t> ignored_at;       // column of each ignored name
  std::size_t pos = 0;
  for (int cell = 0;; ++cell) {
    const std::size_t comma = line.find(',', pos);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::string_view raw = line.substr(pos, end - pos);
    std::size_t start = pos;
    while (start < end && is_blank(line[start])) ++start;
    std::string_view name = trim(raw);
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') {
      name = name.substr(1, name.size() - 2);
    }
    const std::size_t col = start + 1;
    if (annotating && is_annotation_name(name)) {
      fail(path, line_no, col,
           "the input already has a column " + quoted_excerpt(name) +
               " (is it an annotated file?); remove it first");
    }
    const NameMeaning m = meaning_of(name);
    if (m.role != kIgnored && layout.column[m.role] != -1 &&
        layout.names[layout.column[m.role]] == name) {
      fail(path, line_no, col, "duplicate column " + quoted_excerpt(name));
    }
    layout.names.emplace_back(name);
    layout.cell_start.push_back(start);
    if (m.role == kIgnored) {
      layout.roles.push_back(kIgnored);
      if (report != nullptr) {
        report->ignored_columns.emplace_back(name);
        ignored_at.push_back(col);
      }
    } else {
      const bool is_sigma = m.role >= kSigma0;
      const int family = is_sigma ? 1 : 0;
      const char* base = is_sigma ? "sigma" : "brdf";
      if (m.role >= kBrdf0) {
        // brdf and brdf_r (or sigma and sigma_r) cannot both be given.
        if ((m.rgb && single[family]) || (!m.rgb && rgb_count[family] > 0)) {
          fail(path, line_no, col,
               "column " + quoted_excerpt(name) + " mixes one-channel and RGB " + base +
                   " columns: give '" + base + "' or '" + base + "_r', '" + base + "_g', '" + base +
                   "_b'");
        }
        if (m.rgb) {
          ++rgb_count[family];
        } else {
          single[family] = true;
        }
      }
      layout.column[m.role] = cell;
      layout.roles.push_back(static_cast<Role>(m.role));
    }
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (report != nullptr && !ignored_at.empty()) warn_ignored(path, line_no, ignored_at, report);
  settle_channels(path, line_no, require_brdf, single, rgb_count, &layout);
  return layout;
}

// ---------------------------------------------------------------------------------------
// Cells.

struct RowContext {
  const std::string* path;
  const Layout* layout;
  std::size_t line_no;
};

[[noreturn]] void fail_cell(const RowContext& ctx, std::size_t col, int cell,
                            const std::string& message) {
  fail(*ctx.path, ctx.line_no, col,
       "column " + quoted_excerpt(ctx.layout->names[cell]) + ": " + message);
}

// The finite number that the trimmed cell [b, e) at column col holds, or the error.
double read_number(const RowContext& ctx, std::size_t col, int cell, const char* b, const char* e) {
  if (b == e) fail_cell(ctx, col, cell, "empty cell");
  double v = 0.0;
  const std::errc ec = parse_double(b, e, &v);
  if (ec != std::errc()) {
    const std::string text(b, e);
    fail_cell(ctx, col, cell,
              ec == std::errc::result_out_of_range
                  ? quoted_excerpt(text) + " is out of the range of a double"
                  : quoted_excerpt(text) + " is not a number");
  }
  if (!std::isfinite(v)) {
    fail_cell(ctx, col, cell,
              quoted_excerpt(std::string_view(b, e - b)) + " is not a finite number");
  }
  return v;
}

// Parses one data row: values[role] for every role present. Throws with the location.
void parse_row(std::string_view line, bool ended_by_newline, const RowContext& ctx,
               double* values) {
  const Layout& layout = *ctx.layout;
  const std::size_t n = layout.roles.size();
  if (!ended_by_newline) {
    // The last line of the file has no line end: with too few cells it was cut short.
    const std::size_t cells = std::count(line.begin(), line.end(), ',') + 1;
    if (cells < n) {
      fail(*ctx.path, ctx.line_no, line.size() + 1,
           "truncated last line: the file ends after " + std::to_string(cells) + " of " +
               std::to_string(n) + " cells");
    }
  }
  const char* const base = line.data();
  const char* const line_end = base + line.size();
  const char* p = base;
  std::size_t cell = 0;
  while (true) {
    if (cell >= n) {
      fail(*ctx.path, ctx.line_no, (p - base) + 1,
           "row has more cells than the header's " + std::to_string(n));
    }
    const Role role = layout.roles[cell];
    const char* cell_end = nullptr;
    if (role == kIgnored) {
      const char* comma = static_cast<const char*>(std::memchr(p, ',', line_end - p));
      cell_end = comma == nullptr ? line_end : comma;
    } else {
      // The common cell, a finite number up to the comma or the line end, is read in one
      // pass (core/parse.h parse_finite_prefix); anything else (blanks, an error) as a
      // trimmed cell.
      double v = 0.0;
      const char* b = p;
      const char* e = parse_finite_prefix(p, line_end, &v);
      if (e != nullptr && (e == line_end || *e == ',')) {
        cell_end = e;
      } else {
        const char* comma = static_cast<const char*>(std::memchr(p, ',', line_end - p));
        cell_end = comma == nullptr ? line_end : comma;
        e = cell_end;
        while (b < e && is_blank(*b)) ++b;
        while (e > b && is_blank(e[-1])) --e;
        v = read_number(ctx, (b - base) + 1, static_cast<int>(cell), b, e);
      }
      const std::size_t col = (b - base) + 1;
      if ((role == kThetaI || role == kThetaO) && !(v >= 0.0 && v <= 90.0)) {
        fail_cell(ctx, col, static_cast<int>(cell),
                  quoted_excerpt(std::string_view(b, e - b)) + " is outside [0, 90] degrees");
      }
      if (role >= kSigma0 && !(v > 0.0)) {
        fail_cell(ctx, col, static_cast<int>(cell),
                  "sigma must be > 0, got " + quoted_excerpt(std::string_view(b, e - b)));
      }
      values[role] = v;
    }
    ++cell;
    if (cell_end == line_end) break;
    p = cell_end + 1;
  }
  if (cell < n) {
    fail(*ctx.path, ctx.line_no, line.size() + 1,
         "row has " + std::to_string(cell) + " cells, the header has " + std::to_string(n));
  }
}

// The header row: skips blank lines and comments (passing them to on_other) up to it.
// Throws for a file that has none.
template <typename OnOther>
std::string_view find_header(LineSource& src, const std::string& path, OnOther on_other) {
  std::string_view line;
  bool newline = false;
  while (src.next(&line, &newline)) {
    const LineKind kind = classify(line);
    if (kind == LineKind::kContent) return line;
    on_other(kind, line);
  }
  fail(path, std::max<std::size_t>(src.line_number(), 1), 1,
       src.line_number() == 0 ? "empty file: no header row"
                              : "no header row (only comments or blank lines)");
}

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Gives back room reserved for rows that did not come, beyond the rounding to whole huge
// pages (core/memory.h).
void shrink_if_loose(std::vector<double>& v) {
  constexpr std::size_t kHugePage = (std::size_t{2} << 20) / sizeof(double);
  if (v.capacity() > v.size() + v.size() / 4 + kHugePage) v.shrink_to_fit();
}

// Every array of a Dataset that holds one number per sample, in a fixed order.
std::vector<std::vector<double>*> sample_arrays(Dataset& d) {
  std::vector<std::vector<double>*> out = {&d.theta_i, &d.phi_i, &d.theta_o, &d.phi_o, &d.lx,
                                           &d.ly,      &d.lz,    &d.vx,      &d.vy,    &d.vz,
                                           &d.hx,      &d.hy,    &d.hz};
  for (int ch = 0; ch < d.channels; ++ch) {
    out.push_back(&d.brdf[ch]);
    if (d.has_sigma) out.push_back(&d.sigma[ch]);
  }
  return out;
}

// One run of whole lines of the file, parsed on its own so that runs can be parsed at the
// same time, each into its own range of the Dataset's rows.
struct Run {
  std::string_view text;
  std::size_t first_line = 0;         // file line number of its first line
  std::size_t first_row = 0;          // index of its first data row in the Dataset
  std::size_t lines = 0;              // physical lines
  std::size_t rows = 0;               // data rows
  std::vector<std::string> comments;  // the text of its comment lines, in order
  std::size_t negative_values = 0;
  std::exception_ptr error;  // what parsing it threw
};

// Counts the run's lines and data rows: at the speed of memchr when every line starts as a
// number (io/lines.h count_lines), else (comments, blank lines, an indented or bad row) line
// by line.
void count_rows(Run* run) {
  const LineCount count = count_lines(run->text);
  run->lines = count.lines;
  run->rows = count.lines;
  if (count.not_numbers == 0) return;
  run->lines = 0;
  run->rows = 0;
  for_each_line(run->text, [&](std::string_view line, bool) {
    ++run->lines;
    if (classify(line) == LineKind::kContent) ++run->rows;
  });
}

// Parses the run's rows into data rows first_row ... first_row + rows - 1 (already there).
// Throws Error at the first bad row.
void parse_run(const std::string& path, const Layout& layout, Run* run, Dataset* data) {
  run->comments.clear();
  run->negative_values = 0;
  RowContext ctx{&path, &layout, run->first_line};
  std::size_t row = run->first_row;
  std::array<double, kValueRoles> values{};
  for_each_line(run->text, [&](std::string_view line, bool ended_by_newline) {
    const LineKind kind = classify(line);
    if (kind == LineKind::kContent) {
      parse_row(line, ended_by_newline, ctx, values.data());
      for (int ch = 0; ch < layout.channels; ++ch) {
        if (values[kBrdf0 + ch] < 0.0) ++run->negative_values;
      }
      data->set_sample(row++, values[kThetaI], values[kPhiI], values[kThetaO], values[kPhiO],
                       &values[kBrdf0], layout.has_sigma ? &values[kSigma0] : nullptr);
    } else if (kind == LineKind::kComment) {
      run->comments.push_back(comment_text(line));
    }
    ++ctx.line_no;
  });
}

// Reserves *data for the whole file from the mean row length of its first block (`rows`
// data rows in `block`), so a large file does not pay for repeated growth (and its transient
// double memory).
void reserve_for_file(const LineSource& src, std::string_view block, std::size_t rows,
                      Dataset* data) {
  std::size_t expected = data->size() + rows;
  if (src.file_size() > src.bytes_consumed()) {
    const double row_bytes = static_cast<double>(block.size()) / static_cast<double>(rows);
    const double rest = static_cast<double>(src.file_size() - src.bytes_consumed());
    expected += static_cast<std::size_t>(rest / row_bytes * 1.02) + 64;
  }
  data->reserve(expected);  // advised for huge pages (core/memory.h)
}

// Reads the data rows after the header into *data (its channels and sigma set from the
// layout), adding their negative values and comments to *rep. The rows come in blocks of
// whole lines (a read chunk, 8 MiB). A block of a regular file is split into runs
// (io/chunked_input.h run_count); their rows are counted, the Dataset grown by that many, and
// the runs parsed at the same time on `threads` threads, each into its own rows. A pipe or a
// device is read the same way as one run per block, in this thread. Throws the first error in
// file order.
void read_rows(LineSource& src, const std::string& path, const Layout& layout, int threads,
               Dataset* data, CsvReadReport* rep) {
  const std::vector<std::vector<double>*> arrays = sample_arrays(*data);
  if (!src.is_regular_file()) threads = 1;
  std::vector<Run> runs;
  bool reserved = false;
  std::string_view block;
  while (src.next_block(&block)) {
    runs.clear();
    for (std::string_view text : split_at_lines(block, run_count(block.size(), threads))) {
      runs.emplace_back().text = text;
    }
    const int n_runs = static_cast<int>(runs.size());
    const int run_threads = n_runs == 1 ? 1 : threads;
    parallel_for(n_runs, run_threads, [&](int k) { count_rows(&runs[k]); });
    std::size_t rows = 0;
    for (Run& run : runs) {
      run.first_line = src.line_number() + 1;
      run.first_row = data->size() + rows;
      src.add_lines(run.lines);
      rows += run.rows;
    }
    if (!reserved && rows > 0) {
      reserved = true;
      reserve_for_file(src, block, rows, data);
    }
    // Growing the arrays touches their new memory, one array per part; the pages were
    // mostly provided while the previous block was parsed.
    const std::size_t new_size = data->size() + rows;
    const int n_arrays = static_cast<int>(arrays.size());
    allocate_or_explain(
        static_cast<double>(new_size) * n_arrays * sizeof(double),
        std::to_string(new_size) + " samples of '" + path + "'",
        [&] { parallel_for(n_arrays, run_threads, [&](int a) { arrays[a]->resize(new_size); }); });
    // Parse the runs, then have the kernel provide the pages for the next block's rows
    // (as many as this block's, or fewer at the end of the file), so that its page faults
    // share the threads with the parsing; and read the next chunk while they run.
    std::size_t ahead = 0;
    if (n_runs > 1 && src.file_size() > src.bytes_consumed()) {
      const double rest_rows = static_cast<double>(src.file_size() - src.bytes_consumed()) *
                               static_cast<double>(rows) / static_cast<double>(block.size());
      ahead = std::min(rows, static_cast<std::size_t>(rest_rows) + 1);
    }
    // The first part reads the next chunk meanwhile (the block's text stays where it is).
    const int reader = run_threads > 1 ? 1 : 0;
    parallel_for(reader + n_runs + (ahead > 0 ? n_arrays : 0), run_threads, [&](int part) {
      if (part < reader) {
        src.read_ahead();
        return;
      }
      const int k = part - reader;
      if (k >= n_runs) {
        populate_ahead(*arrays[k - n_runs], new_size, new_size + ahead);
        return;
      }
      try {
        parse_run(path, layout, &runs[k], data);
      } catch (...) {
        runs[k].error = std::current_exception();
      }
    });
    for (Run& run : runs) {
      if (run.error) std::rethrow_exception(run.error);  // the first in file order
      rep->negative_values += run.negative_values;
      rep->comment_lines += run.comments.size();
      for (std::string& c : run.comments) rep->comments.push_back(std::move(c));
    }
  }
}

// Warns when every theta_i and theta_o is below pi/2: degrees are wanted, and such angles
// look like radians.
void warn_if_radians(const std::string& path, const Dataset& data, CsvReadReport* rep) {
  double largest = 0.0;
  for (const double t : data.theta_i) largest = std::max(largest, t);
  for (const double t : data.theta_o) largest = std::max(largest, t);
  if (data.size() >= 3 && largest > 0.0 && largest <= 1.5707963267948966) {
    rep->warnings.push_back(path + ": every theta_i and theta_o is at most " +
                            format_sig(largest, 4) +
                            ", below pi/2: were the angles written in radians? The format "
                            "wants degrees (docs/sample-format.md)");
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------

Dataset read_samples_csv(const std::string& path, CsvReadReport* report, int threads,
                         bool hash_file) {
  CsvReadReport local;
  CsvReadReport& rep = report != nullptr ? *report : local;
  rep = CsvReadReport{};
  LineSource src(path);
  std::optional<Sha256> hash;
  if (hash_file && report != nullptr) src.hash_into(&hash.emplace());

  const std::string_view header = find_header(src, path, [&](LineKind kind, std::string_view line) {
    if (kind == LineKind::kComment) {
      ++rep.comment_lines;
      rep.comments.push_back(comment_text(line));
    }
  });
  const std::size_t header_line = src.line_number();
  const Layout layout = parse_header(header, path, header_line, /*require_brdf=*/true,
                                     /*annotating=*/false, &rep);

  Dataset data;
  data.channels = layout.channels;
  data.has_sigma = layout.has_sigma;
  data.source = path;
  read_rows(src, path, layout, threads > 0 ? threads : hardware_threads(), &data, &rep);
  if (data.empty()) fail(path, header_line, 1, "no data rows after the header");
  rep.data_rows = data.size();
  if (rep.negative_values > 0) {
    rep.warnings.push_back(path + ": " + std::to_string(rep.negative_values) +
                           " negative BRDF values, kept as measured (noise around zero); the "
                           "fit uses them as they are");
  }
  warn_if_radians(path, data, &rep);
  for (auto* v : sample_arrays(data)) shrink_if_loose(*v);
  if (hash) rep.sha256 = hash->hex();  // read_rows read the file to its end
  return data;
}

namespace {

// Refuses what the reader would refuse, before anything is written.
void check_writable(const std::string& path, const Dataset& data) {
  const std::string where = "cannot write samples to '" + path + "': ";
  if (data.channels != 1 && data.channels != 3) {
    throw Error(where + "channel count must be 1 or 3, got " + std::to_string(data.channels));
  }
  const std::size_t n = data.size();
  if (data.theta_i.size() != n || data.phi_i.size() != n || data.theta_o.size() != n ||
      data.phi_o.size() != n) {
    throw Error(where + "the dataset has no angles for every sample");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto bad = [&](const std::string& what, double v) {
      std::string text;
      append_number(text, v);
      throw Error(where + "sample " + std::to_string(i) + " has " + what + " = " + text +
                  ", which a sample file cannot hold");
    };
    for (auto [v, name] :
         {std::pair{data.theta_i[i], "theta_i"}, std::pair{data.theta_o[i], "theta_o"}}) {
      if (!(v >= 0.0 && v <= 90.0)) bad(name, v);
    }
    if (!std::isfinite(data.phi_i[i])) bad("phi_i", data.phi_i[i]);
    if (!std::isfinite(data.phi_o[i])) bad("phi_o", data.phi_o[i]);
    for (int ch = 0; ch < data.channels; ++ch) {
      if (!std::isfinite(data.brdf[ch][i])) bad("brdf", data.brdf[ch][i]);
      if (data.has_sigma && !(std::isfinite(data.sigma[ch][i]) && data.sigma[ch][i] > 0.0)) {
        bad("sigma", data.sigma[ch][i]);
      }
    }
  }
}

void write_checked(std::ostream& os, const Dataset& data,
                   const std::vector<std::string>& comment_lines) {
  const std::size_t n = data.size();
  std::string out;
  out.reserve(kFlushBytes + 4096);
  for (const std::string& comment : comment_lines) {
    std::string_view rest(comment);
    while (true) {
      const std::size_t nl = rest.find('\n');
      std::string_view piece = rest.substr(0, nl);
      if (!piece.empty() && piece.back() == '\r') piece.remove_suffix(1);
      out += piece.empty() ? "#" : "# ";
      out += piece;
      out += '\n';
      if (nl == std::string_view::npos) break;
      rest.remove_prefix(nl + 1);
    }
  }
  out += "theta_i,phi_i,theta_o,phi_o";
  if (data.channels == 1) {
    out += data.has_sigma ? ",brdf,sigma\n" : ",brdf\n";
  } else {
    out += ",brdf_r,brdf_g,brdf_b";
    out += data.has_sigma ? ",sigma_r,sigma_g,sigma_b\n" : "\n";
  }
  for (std::size_t i = 0; i < n; ++i) {
    append_number(out, data.theta_i[i]);
    out += ',';
    append_number(out, data.phi_i[i]);
    out += ',';
    append_number(out, data.theta_o[i]);
    out += ',';
    append_number(out, data.phi_o[i]);
    for (int ch = 0; ch < data.channels; ++ch) {
      out += ',';
      append_number(out, data.brdf[ch][i]);
    }
    if (data.has_sigma) {
      for (int ch = 0; ch < data.channels; ++ch) {
        out += ',';
        append_number(out, data.sigma[ch][i]);
      }
    }
    out += '\n';
    if (out.size() >= kFlushBytes) {
      os.write(out.data(), static_cast<std::streamsize>(out.size()));
      out.clear();
    }
  }
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
}

}  // namespace

void write_samples_csv(const std::string& path, const Dataset& data,
                       const std::vector<std::string>& comment_lines) {
  check_writable(path, data);
  write_file_atomically(path, [&](std::ostream& os) { write_checked(os, data, comment_lines); });
}

void write_samples_csv(std::ostream& out, const std::string& name, const Dataset& data,
                       const std::vector<std::string>& comment_lines) {
  check_writable(name, data);
  write_checked(out, data, comment_lines);
}

CsvAnnotateReport annotate_samples_csv(const std::string& in_path, const std::string& out_path,
                                       const ModelParams& model) {
  validate(model);
  CsvAnnotateReport rep;
  const std::vector<double> x = model.full_vector();
  write_file_atomically(out_path, [&](std::ostream& os) {
    LineSource src(in_path);
    std::string out;
    out.reserve(kFlushBytes + 4096);
    const auto flush_if_full = [&] {
      if (out.size() >= kFlushBytes) {
        os.write(out.data(), static_cast<std::streamsize>(out.size()));
        out.clear();
      }
    };
    const auto copy_line = [&](LineKind, std::string_view line) {
      out += line;
      out += '\n';
      flush_if_full();
    };
    const std::string_view header = find_header(src, in_path, copy_line);
    const std::size_t header_line = src.line_number();
    CsvReadReport header_report;
    const Layout layout = parse_header(header, in_path, header_line, /*require_brdf=*/false,
                                       /*annotating=*/true, &header_report);
    rep.warnings = header_report.warnings;
    out += header;
    if (model.channels == 1) {
      out += ",intensity,brdf_model\n";
    } else {
      out += ",intensity_r,intensity_g,intensity_b,brdf_model_r,brdf_model_g,brdf_model_b\n";
    }

    RowContext ctx{&in_path, &layout, 0};
    std::array<double, kValueRoles> values{};
    std::array<double, kMaxChannels> in{};
    std::string_view line;
    bool newline = false;
    while (src.next(&line, &newline)) {
      const LineKind kind = classify(line);
      if (kind != LineKind::kContent) {
        copy_line(kind, line);
        continue;
      }
      ctx.line_no = src.line_number();
      parse_row(line, newline, ctx, values.data());
      for (int ch = 0; ch < layout.channels; ++ch) {
        if (values[kBrdf0 + ch] < 0.0) ++rep.negative_values;
      }
      const Vec3<double> l = direction_from_degrees(values[kThetaI], values[kPhiI]);
      const Vec3<double> v = direction_from_degrees(values[kThetaO], values[kPhiO]);
      model_intensity(model.lobe, model.channels, x.data(), l, v, in.data());
      // At theta_i = 90 cos theta_i is 0 (direction_from_degrees makes it exact): no model BRDF.
      const bool brdf_defined = values[kThetaI] < 90.0;
      if (!brdf_defined) ++rep.undefined_brdf_rows;
      std::array<double, kMaxChannels> brdf{};
      for (int ch = 0; ch < model.channels; ++ch) {
        if (brdf_defined) brdf[ch] = brdf_from_intensity(in[ch], l.z());
        if (!std::isfinite(in[ch]) || !std::isfinite(brdf[ch])) {
          fail(in_path, ctx.line_no, 1,
               "the model's " + std::string(std::isfinite(in[ch]) ? "BRDF" : "intensity") +
                   " is not a finite number at this row (intensity / cos theta_i overflows); "
                   "nothing written");
        }
      }
      out += line;
      for (int ch = 0; ch < model.channels; ++ch) {
        out += ',';
        append_number(out, in[ch]);
      }
      for (int ch = 0; ch < model.channels; ++ch) {
        out += ',';
        if (brdf_defined) append_number(out, brdf[ch]);
      }
      out += '\n';
      ++rep.data_rows;
      flush_if_full();
    }
    if (rep.data_rows == 0) fail(in_path, header_line, 1, "no data rows after the header");
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
  });
  return rep;
}

}  // namespace anisofit
