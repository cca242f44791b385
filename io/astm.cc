#include "io/astm.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/parse.h"
#include "io/lines.h"

namespace anisofit {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

Dataset read_astm(const std::string& path, const DomainOptions& domain, ReadReport* report,
                  AngleUnit angles) {
  const std::string text = read_text_file(path);
  auto fail = [&](std::size_t line, const std::string& msg) -> Error {
    return Error(path + ":" + std::to_string(line) + ": " + msg);
  };
  std::optional<std::uint64_t> num_points;
  std::vector<std::string> vars;
  std::array<int, 4> angle_col{-1, -1, -1, -1};  // theta_i, phi_i, theta_s, phi_s
  std::vector<int> channel_cols;
  Dataset data;
  data.source = path;
  std::optional<SampleSink> sink;
  std::size_t line_no = 0, rows = 0;
  for_each_line(text, [&](std::string_view line, bool) {
    const std::size_t line_start = line.data() - text.data();
    ++line_no;
    const std::vector<std::string_view> f = split_fields(line, ", \t");
    if (f.empty()) return;
    const bool numeric = parse_finite(f[0]).has_value() || f[0].front() == '-' ||
                         f[0].front() == '.' ||
                         std::isdigit(static_cast<unsigned char>(f[0].front()));
    if (!numeric) {
      if (sink) throw fail(line_no, "header keyword '" + std::string(f[0]) + "' after the data");
      const std::string key = lower(f[0]);
      if (key == "num_points") {
        num_points = f.size() == 2 ? parse_count(f[1]) : std::nullopt;
        if (!num_points) throw fail(line_no, "NUM_POINTS needs one count");
      } else if (key == "vars") {
        for (std::size_t k = 1; k < f.size(); ++k) vars.push_back(lower(f[k]));
        const std::array<std::string_view, 4> names = {"theta_i", "phi_i", "theta_s", "phi_s"};
        for (std::size_t k = 0; k < vars.size(); ++k) {
          bool angle = false;
          for (int a = 0; a < 4; ++a) {
            if (vars[k] == names[a]) {
              if (angle_col[a] >= 0) throw fail(line_no, "VARS names " + vars[k] + " twice");
              angle_col[a] = static_cast<int>(k), angle = true;
            }
          }
          if (!angle) channel_cols.push_back(static_cast<int>(k));
        }
        for (int a = 0; a < 4; ++a) {
          if (angle_col[a] < 0) {
            throw fail(line_no, "VARS lacks " + std::string(names[a]) +
                                    " (it needs theta_i, phi_i, theta_s, phi_s and the channels)");
          }
        }
        if (channel_cols.size() != 1 && channel_cols.size() != 3) {
          throw fail(line_no, "VARS gives " + std::to_string(channel_cols.size()) +
                                  " channels; anisofit reads 1 or 3 (R, G, B)");
        }
      } else {
        std::string c(line);
        while (!c.empty() && c.back() == ' ') c.pop_back();
        report->comments.push_back(c);
      }
      return;
    }
    if (!sink) {
      if (!num_points) throw fail(line_no, "data before NUM_POINTS (the header must give it)");
      if (vars.empty()) throw fail(line_no, "data before VARS (the header must name the columns)");
      data.channels = static_cast<int>(channel_cols.size());
      // Room for NUM_POINTS rows, but no more than the rest of the file can hold (a row is at
      // least one character and one separator per column), so that a short file claiming
      // 10^12 points asks for no more memory than its own size.
      const std::uint64_t most_rows = (text.size() - line_start + 1) / (2 * vars.size());
      data.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(*num_points, most_rows)));
      sink.emplace(&data, domain, report);
    }
    if (f.size() != vars.size()) {
      throw fail(line_no, std::to_string(f.size()) + " fields, " + std::to_string(vars.size()) +
                              " expected (VARS)");
    }
    std::vector<double> x(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) {
      const auto v = parse_finite(f[k]);
      if (!v) {
        throw fail(line_no, "field " + std::to_string(k + 1) + " (" + vars[k] + ") '" +
                                std::string(f[k]) + "' is not a finite number");
      }
      x[k] = *v;
    }
    ++rows;
    ++report->records;
    double ti, to;
    for (int a : {0, 2}) {
      if (x[angle_col[a]] < 0.0) {
        throw fail(line_no,
                   vars[angle_col[a]] + " " + std::string(f[angle_col[a]]) + " is negative");
      }
    }
    // Refused where it cannot be an angle in the file's unit (degrees read as radians would
    // wrap around the sphere and be fitted as other directions).
    for (int a = 0; a < 4; ++a) {
      const std::string why =
          angle_refusal(vars[angle_col[a]], x[angle_col[a]], a % 2 == 0, angles);
      if (!why.empty()) throw fail(line_no, why);
    }
    // Both angles converted, whether or not the first is above the horizon.
    const bool light_above = theta_degrees_from(x[angle_col[0]], angles, &ti);
    const bool view_above = theta_degrees_from(x[angle_col[2]], angles, &to);
    const bool above = light_above && view_above;
    if (!above) {
      ++report->below_horizon;
      return;
    }
    double values[3];
    for (std::size_t c = 0; c < channel_cols.size(); ++c) values[c] = x[channel_cols[c]];
    const double scale = angles == AngleUnit::kRadians ? kRadToDeg : 1.0;
    sink->add(ti, x[angle_col[1]] * scale, to, x[angle_col[3]] * scale, values);
  });
  if (!sink) throw fail(line_no, "no data rows");
  if (rows != *num_points) {
    throw fail(line_no, "NUM_POINTS says " + std::to_string(*num_points) + " rows, the file has " +
                            std::to_string(rows) + (rows < *num_points ? " (truncated?)" : ""));
  }
  sink->finish(path);
  if (angles == AngleUnit::kDegrees) {
    report->warnings.push_back("'" + path + "': angles read as degrees (--angles degrees)");
  }
  return data;
}

}  // namespace anisofit
