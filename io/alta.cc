#include "io/alta.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/parse.h"
#include "io/lines.h"

namespace anisofit {

namespace {

enum class AltaInput { kSpherical, kIsoProjected, kRusin3, kRusin4 };

struct InputSpec {
  std::string_view name;
  AltaInput input;
  int dim;
  bool isotropic;
};

constexpr std::array<InputSpec, 4> kInputs = {{
    {"SPHERICAL_TL_PL_TV_PV", AltaInput::kSpherical, 4, false},
    {"ISOTROPIC_TL_TV_PROJ_DPHI", AltaInput::kIsoProjected, 3, true},
    {"RUSIN_TH_TD_PD", AltaInput::kRusin3, 3, true},
    {"RUSIN_TH_PH_TD_PD", AltaInput::kRusin4, 4, false},
}};

Vec3<double> spherical(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// What the header says, from the '#' lines before the first data row.
struct AltaHeader {
  int dim_in = -1, dim_out = -1, vs = 0;  // #DIM n m (-1 until given), #VS k
  std::size_t dim_line = 0;               // the line of #DIM
  const InputSpec* input = nullptr;       // #PARAM_IN
  std::optional<bool> cosine_factor;      // #PARAM_OUT: the values are BRDF * cos theta_l
};

Error error_at(const std::string& path, std::size_t line, const std::string& msg) {
  return Error(path + ":" + std::to_string(line) + ": " + msg);
}

// Reads one '#' line of the header (fields f) into *h; a line that is no keyword of the
// header is a comment, kept in report->comments. Throws for a keyword whose value is wrong,
// and for binary data.
void read_header_line(const std::string& path, std::size_t line_no, std::string_view line,
                      const std::vector<std::string_view>& f, AltaHeader* h, ReadReport* report) {
  const std::string_view key = f[0];
  if (key == "#DIM") {
    if (f.size() != 3) throw error_at(path, line_no, "#DIM needs two numbers: inputs and outputs");
    const auto a = parse_count(f[1]), b = parse_count(f[2]);
    if (!a || !b || *a == 0 || *a > 16 || *b == 0 || *b > 16) {
      throw error_at(path, line_no,
                     "#DIM needs two positive counts, got '" + std::string(f[1]) + " " +
                         std::string(f[2]) + "'");
    }
    h->dim_in = static_cast<int>(*a), h->dim_out = static_cast<int>(*b), h->dim_line = line_no;
  } else if (key == "#PARAM_IN") {
    if (f.size() != 2) throw error_at(path, line_no, "#PARAM_IN needs one name");
    for (const InputSpec& s : kInputs) {
      if (s.name == f[1]) h->input = &s;
    }
    if (!h->input) {
      std::string known;
      for (const InputSpec& s : kInputs) known += (known.empty() ? "" : ", ") + std::string(s.name);
      throw error_at(path, line_no,
                     "unknown input parametrisation '" + std::string(f[1]) + "' (anisofit reads " +
                         known + ")");
    }
  } else if (key == "#PARAM_OUT") {
    if (f.size() != 2) throw error_at(path, line_no, "#PARAM_OUT needs one name");
    if (f[1] == "INV_STERADIAN") {
      h->cosine_factor = false;
    } else if (f[1] == "INV_STERADIAN_COSINE_FACTOR") {
      h->cosine_factor = true;
    } else {
      throw error_at(path, line_no,
                     "unknown output parametrisation '" + std::string(f[1]) +
                         "' (anisofit reads INV_STERADIAN, INV_STERADIAN_COSINE_FACTOR)");
    }
  } else if (key == "#VS") {
    const auto k = f.size() == 2 ? parse_count(f[1]) : std::nullopt;
    if (!k || *k > 2) throw error_at(path, line_no, "#VS needs 0, 1 or 2");
    h->vs = static_cast<int>(*k);
  } else if (key == "#ALTA" && f.size() >= 3 && f[1] == "FORMAT" && f[2] != "TEXT") {
    throw error_at(path, line_no, "binary ALTA data is not read; convert it to text with ALTA");
  } else {
    std::string c(line.substr(1));
    while (!c.empty() && c.back() == ' ') c.pop_back();
    report->comments.push_back(c);
  }
}

// Checks, at the first data row (line_no), that the header is complete and that #DIM agrees
// with #PARAM_IN and gives 1 or 3 outputs. Without #PARAM_OUT the values are read as
// INV_STERADIAN, with a warning.
void finish_header(const std::string& path, std::size_t line_no, AltaHeader* h,
                   ReadReport* report) {
  if (h->dim_in < 0) {
    throw error_at(path, line_no, "data before #DIM (the header must give #DIM n m)");
  }
  if (!h->input) throw error_at(path, line_no, "data before #PARAM_IN (the header must name it)");
  if (h->input->dim != h->dim_in) {
    throw error_at(path, h->dim_line,
                   "#DIM gives " + std::to_string(h->dim_in) + " inputs but " +
                       std::string(h->input->name) + " has " + std::to_string(h->input->dim));
  }
  if (h->dim_out != 1 && h->dim_out != 3) {
    throw error_at(
        path, h->dim_line,
        "#DIM gives " + std::to_string(h->dim_out) + " outputs; anisofit reads 1 or 3 (RGB)");
  }
  if (!h->cosine_factor) {
    h->cosine_factor = false;
    report->warnings.push_back(path + ": no #PARAM_OUT; values read as INV_STERADIAN (BRDF)");
  }
}

// The light and view directions of a row from its inputs x (fields f, in the file's unit).
// Each input is refused where it cannot be an angle in that unit (degrees read as radians
// would wrap around the sphere and be fitted as other directions), in file order, so that the
// first bad field is the one named.
void row_directions(const std::string& path, std::size_t line_no, AltaInput input,
                    const std::vector<std::string_view>& f, const double* x, AngleUnit angles,
                    Vec3<double>* l, Vec3<double>* v) {
  auto check = [&](double value, bool is_polar, const std::string& what) {
    const std::string why = angle_refusal(what, value, is_polar, angles);
    if (!why.empty()) throw error_at(path, line_no, why);
  };
  auto field = [](int k) { return "field " + std::to_string(k + 1); };
  auto polar = [&](int k) {
    if (x[k] < 0.0) {
      throw error_at(path, line_no,
                     field(k) + ": polar angle " + std::string(f[k]) + " is negative");
    }
    check(x[k], true, field(k));
    return radians_from(x[k], angles);
  };
  auto azimuth = [&](int k) {
    check(x[k], false, field(k));
    return radians_from(x[k], angles);
  };
  double r[4];
  switch (input) {
    case AltaInput::kSpherical:
      r[0] = polar(0), r[1] = azimuth(1), r[2] = polar(2), r[3] = azimuth(3);
      *l = spherical(r[0], r[1]);
      *v = spherical(r[2], r[3]);
      break;
    case AltaInput::kIsoProjected:
      r[0] = polar(0);
      // The view's polar angle is the length of (fields 2, 3).
      check(std::hypot(x[1], x[2]), true, "fields 2 and 3");
      r[1] = radians_from(x[1], angles), r[2] = radians_from(x[2], angles);
      *l = spherical(r[0], 0.0);
      *v = spherical(std::hypot(r[1], r[2]), std::atan2(r[2], r[1]));
      break;
    case AltaInput::kRusin3:
      r[0] = polar(0), r[1] = polar(1), r[2] = azimuth(2);
      directions_from_half_diff(r[0], 0.0, r[1], r[2], l, v);
      break;
    case AltaInput::kRusin4:
      r[0] = polar(0), r[1] = azimuth(1), r[2] = polar(2), r[3] = azimuth(3);
      directions_from_half_diff(r[0], r[1], r[2], r[3], l, v);
      break;
  }
}

// The BRDF values of a row, and with #VS their sigmas (half the interval's width, or the
// half-width given), from its outputs `out`; divided by cos theta_l (lz) when the file holds
// BRDF * cos. Throws for an interval that is empty or reversed.
void row_values(const std::string& path, std::size_t line_no, const AltaHeader& h,
                const double* out, double lz, double* values, double* sigmas) {
  const int dim_out = h.dim_out, vs = h.vs;
  for (int c = 0; c < dim_out; ++c) {
    values[c] = out[c];
    if (vs == 2) {
      const double lo = out[dim_out + 2 * c], hi = out[dim_out + 2 * c + 1];
      sigmas[c] = 0.5 * (hi - lo);
    } else if (vs == 1) {
      sigmas[c] = out[dim_out + c];
    }
    if (vs > 0 && !(sigmas[c] > 0.0)) {
      throw error_at(path, line_no,
                     "the interval of output " + std::to_string(c + 1) +
                         " is empty or reversed (sigma " + std::to_string(sigmas[c]) + " <= 0)");
    }
    if (*h.cosine_factor) {
      values[c] /= lz;
      if (vs > 0) sigmas[c] /= lz;
    }
  }
}

}  // namespace

Dataset read_alta(const std::string& path, const DomainOptions& domain, ReadReport* report,
                  AngleUnit angles) {
  const std::string text = read_text_file(path);
  AltaHeader h;
  Dataset data;
  data.source = path;
  std::optional<SampleSink> sink;
  std::size_t line_no = 0;
  for_each_line(text, [&](std::string_view line, bool) {
    ++line_no;
    const std::vector<std::string_view> f = split_fields(line, " \t");
    if (f.empty()) return;
    if (f[0].front() == '#') {
      if (!sink) read_header_line(path, line_no, line, f, &h, report);
      return;  // after the header, comments between rows
    }
    if (!sink) {  // first data row: the header is complete
      finish_header(path, line_no, &h, report);
      data.channels = h.dim_out;
      data.has_sigma = h.vs > 0;
      data.isotropic = h.input->isotropic;
      sink.emplace(&data, domain, report);
    }
    const std::size_t want = h.dim_in + h.dim_out + static_cast<std::size_t>(h.vs) * h.dim_out;
    if (f.size() != want) {
      throw error_at(
          path, line_no,
          std::to_string(f.size()) + " fields, " + std::to_string(want) + " expected (" +
              std::to_string(h.dim_in) + " inputs, " + std::to_string(h.dim_out) + " outputs" +
              (h.vs ? ", " + std::to_string(h.vs * h.dim_out) + " interval columns" : "") + ")");
    }
    double x[16 + 3 + 6];
    for (std::size_t k = 0; k < want; ++k) {
      const auto v = parse_finite(f[k]);
      if (!v) {
        throw error_at(path, line_no,
                       "field " + std::to_string(k + 1) + " '" + std::string(f[k]) +
                           "' is not a finite number");
      }
      x[k] = *v;
    }
    ++report->records;
    Vec3<double> l = Vec3<double>::UnitZ(), v = Vec3<double>::UnitZ();
    row_directions(path, line_no, h.input->input, f, x, angles, &l, &v);
    if (l.z() <= 1e-12 || v.z() <= 1e-12) {
      ++report->below_horizon;
      return;
    }
    double values[3], sigmas[3];
    row_values(path, line_no, h, x + h.dim_in, l.z(), values, sigmas);
    sink->add_directions(l, v, values, h.vs > 0 ? sigmas : nullptr);
  });
  if (!sink) throw error_at(path, line_no, "no data rows");
  sink->finish(path);
  if (angles == AngleUnit::kDegrees) {
    report->warnings.push_back("'" + path + "': angles read as degrees (--angles degrees)");
  }
  return data;
}

}  // namespace anisofit
