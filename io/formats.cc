#include "io/formats.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "brdf/units.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "io/alta.h"
#include "io/astm.h"
#include "io/atomic_file.h"
#include "io/csv.h"
#include "io/merl.h"
#include "io/mit.h"
#include "io/rgl.h"
#include "io/sha256.h"
#include "io/tensor_file.h"
#include "io/utia.h"

namespace anisofit {

namespace {

struct FormatEntry {
  SampleFormat format;
  std::string_view name;
  std::array<std::string_view, 3> extensions;  // lower case, with the dot; empty unused
};

constexpr std::array<FormatEntry, 7> kFormats = {{
    {SampleFormat::kCsv, "csv", {".csv", "", ""}},
    {SampleFormat::kUtia, "utia", {".bin", ".exr", ""}},
    {SampleFormat::kAlta, "alta", {".alta", ".data", ".txt"}},
    {SampleFormat::kAstm, "astm", {".astm", "", ""}},
    {SampleFormat::kMerl, "merl", {".binary", ".merl", ""}},
    {SampleFormat::kMit, "mit", {".dat", "", ""}},
    {SampleFormat::kRgl, "rgl", {".bsdf", "", ""}},
}};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string count_text(std::size_t n) { return std::to_string(n); }

}  // namespace

std::string_view format_name(SampleFormat f) {
  for (const FormatEntry& e : kFormats) {
    if (e.format == f) return e.name;
  }
  return "?";
}

std::string format_names() {
  std::string out;
  for (const FormatEntry& e : kFormats) out += (out.empty() ? "" : ", ") + std::string(e.name);
  return out;
}

SampleFormat format_from_name(std::string_view name) {
  for (const FormatEntry& e : kFormats) {
    if (e.name == name) return e.format;
  }
  throw Error("unknown --format '" + std::string(name) + "' (known: " + format_names() + ")");
}

SampleFormat format_from_path(const std::string& path) {
  if (path == "-") return SampleFormat::kCsv;  // standard input carries the CSV format
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  std::string known;
  for (const FormatEntry& e : kFormats) {
    for (std::string_view x : e.extensions) {
      if (x.empty()) continue;
      if (x == ext) return e.format;
      known += (known.empty() ? "" : " ") + std::string(x);
    }
  }
  throw Error("'" + path + "': cannot tell the format from the extension '" + ext +
              "' (known: " + known + "); give --format " + format_names());
}

namespace {

// What a format's files are called in a sentence.
std::string_view format_title(SampleFormat f) {
  switch (f) {
    case SampleFormat::kCsv:
      return "anisofit CSV samples";
    case SampleFormat::kUtia:
      return "a UTIA table";
    case SampleFormat::kAlta:
      return "ALTA text data";
    case SampleFormat::kAstm:
      return "ASTM E1392 text";
    case SampleFormat::kMerl:
      return "a MERL binary";
    case SampleFormat::kMit:
      return "an MIT .dat table";
    case SampleFormat::kRgl:
      return "an RGL .bsdf tensor file";
  }
  return "?";
}

// The first bytes of a file (at most `n`), or nothing when it cannot be read as a file.
std::optional<std::string> head_of(const std::string& path, std::size_t n) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

bool looks_binary(std::string_view head) { return head.find('\0') != std::string_view::npos; }

// The text formats, by their header lines: the first word of each of the first lines.
std::optional<SampleFormat> sniff_text(std::string_view head) {
  std::size_t pos = 0;
  if (head.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // a UTF-8 byte order mark
  bool first_row = true;
  for (int lines = 0; pos < head.size() && lines < 200; ++lines) {
    std::size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) end = head.size();
    std::string_view line = head.substr(pos, end - pos);
    pos = end + 1;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string_view> words = split_fields(line, " \t,");
    if (words.empty()) continue;
    const std::string_view w = words[0];
    if (w == "#DIM" || w == "#PARAM_IN" || w == "#PARAM_OUT" || w == "#ALTA") {
      return SampleFormat::kAlta;
    }
    if (w == "NUM_POINTS" || w == "VARS") return SampleFormat::kAstm;
    if (line.front() == '#') continue;
    if (first_row) {
      first_row = false;
      if (line.find(',') != std::string_view::npos &&
          line.find("theta_i") != std::string_view::npos) {
        return SampleFormat::kCsv;
      }
    }
  }
  return std::nullopt;
}

// The binary formats whose header gives the file's size.
std::optional<SampleFormat> sniff_binary(std::string_view head, std::uint64_t bytes) {
  if (has_tensor_magic(head)) return SampleFormat::kRgl;
  if (head.size() >= 4 && head.substr(0, 4) == std::string_view("\x76\x2f\x31\x01", 4)) {
    return SampleFormat::kUtia;  // OpenEXR: the UTIA table as an image
  }
  auto int_at = [&](std::size_t k) {
    std::int32_t v = 0;
    std::memcpy(&v, head.data() + 4 * k, sizeof v);
    return v;
  };
  if (head.size() >= 64) {
    bool mit = int_at(6) == 1 && int_at(7) == 0 && (int_at(9) == 0 || int_at(9) == 1) &&
               (int_at(10) == 1 || int_at(10) == 3);
    double cells = 1.0;
    for (std::size_t k = 0; k < 4 && mit; ++k) {
      mit = int_at(k) > 0 && int_at(k) <= 100000;
      cells *= int_at(k);
    }
    if (mit && 64.0 + 4.0 * int_at(10) * cells == static_cast<double>(bytes)) {
      return SampleFormat::kMit;
    }
  }
  if (head.size() >= 12) {
    bool merl = true;
    double cells = 1.0;
    for (std::size_t k = 0; k < 3 && merl; ++k) {
      merl = int_at(k) > 0 && int_at(k) <= 100000;
      cells *= int_at(k);
    }
    if (merl && 12.0 + 24.0 * cells == static_cast<double>(bytes)) return SampleFormat::kMerl;
  }
  if (bytes == kUtiaValues * sizeof(double)) return SampleFormat::kUtia;
  return std::nullopt;
}

}  // namespace

std::optional<SampleFormat> sniff_format(const std::string& path) {
  if (path == "-") return std::nullopt;
  const std::optional<std::string> head = head_of(path, 16384);
  if (!head || head->empty()) return std::nullopt;
  std::error_code ec;
  const std::uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) return std::nullopt;
  if (const auto b = sniff_binary(*head, bytes)) return b;
  if (looks_binary(*head)) return std::nullopt;
  return sniff_text(*head);
}

SampleFormat format_of_file(const std::string& path, std::string_view given) {
  if (!given.empty()) return format_from_name(given);
  if (path == "-") return SampleFormat::kCsv;
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".dat") {
    // ALTA's own measurement files and MIT's binary tables share the extension: ALTA text
    // by its header lines, anything else is read as MIT (whose reader then says what is wrong).
    const std::optional<std::string> head = head_of(path, 16384);
    if (head && !looks_binary(*head) && sniff_text(*head) == SampleFormat::kAlta) {
      return SampleFormat::kAlta;
    }
    return SampleFormat::kMit;
  }
  try {
    return format_from_path(path);
  } catch (const Error& e) {
    if (const auto sniffed = sniff_format(path)) return *sniffed;
    throw Error(std::string(e.what()) + " (its content matches none of them either)");
  }
}

std::string format_mixup_hint(const std::string& path, SampleFormat tried) {
  const std::optional<SampleFormat> sniffed = sniff_format(path);
  if (!sniffed || *sniffed == tried) return "";
  return "; the file looks like " + std::string(format_title(*sniffed)) + ", not " +
         std::string(format_title(tried)) + ": read it with --format " +
         std::string(format_name(*sniffed));
}

ValueEncoding encoding_from_name(std::string_view name) {
  if (name == "linear") return ValueEncoding::kLinear;
  if (name == "srgb") return ValueEncoding::kSrgb;
  throw Error("unknown --encoding '" + std::string(name) + "' (known: linear, srgb)");
}

AngleUnit angle_unit_from_name(std::string_view name) {
  if (name == "radians") return AngleUnit::kRadians;
  if (name == "degrees") return AngleUnit::kDegrees;
  throw Error("unknown --angles '" + std::string(name) + "' (known: radians, degrees)");
}

std::string_view angle_unit_name(AngleUnit unit) {
  return unit == AngleUnit::kRadians ? "radians" : "degrees";
}

std::string angle_refusal(std::string_view what, double value, bool polar, AngleUnit unit) {
  const bool radians = unit == AngleUnit::kRadians;
  const double most = (polar ? 0.5 : 1.0) * (radians ? 2.0 * kPi : 360.0);
  // 1 % to spare: pi and 2 pi written to two decimals (3.15, 6.29) round up past them.
  if (std::fabs(value) <= most * 1.01) return "";
  const std::string limit = polar ? (radians ? "pi" : "180") : (radians ? "2 pi" : "360");
  return std::string(what) + ": " + (polar ? "polar angle " : "angle ") + format_exact(value) +
         " is beyond " + limit + ", so the file's angles cannot be " +
         std::string(angle_unit_name(unit)) +
         (radians ? " (the format's unit); if they are degrees, read the file with --angles "
                    "degrees"
                  : " (--angles degrees); without it they are read as radians");
}

double radians_from(double value, AngleUnit unit) {
  return unit == AngleUnit::kRadians ? value : value * kDegToRad;
}

Region region_from_name(std::string_view name) {
  std::string known;
  for (Region r : kRegions) {
    if (region_name(r) == name) return r;
    known += (known.empty() ? "" : ", ") + std::string(region_name(r));
  }
  throw Error("unknown region '" + std::string(name) + "' for --exclude (known: " + known + ")");
}

bool keeps_everything(const DomainOptions& d) {
  return d.subsample == 1 && d.max_theta_deg >= 90.0 && d.exclude.empty();
}

void validate(const DomainOptions& domain) {
  if (domain.subsample < 1) throw Error("--subsample must be at least 1");
  if (!(domain.max_theta_deg > 0.0 && domain.max_theta_deg <= 90.0)) {
    throw Error("--max-theta must be in (0, 90] degrees, got " +
                format_exact(domain.max_theta_deg));
  }
}

std::vector<std::string> ReadReport::notes() const {
  std::vector<std::string> out;
  if (!domain.empty()) out.push_back(domain);
  out.insert(out.end(), checks.begin(), checks.end());
  out.insert(out.end(), warnings.begin(), warnings.end());
  return out;
}

std::uint64_t file_size(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("cannot read '" + path + "': not a regular file or missing");
  }
  const std::uintmax_t n = std::filesystem::file_size(path, ec);
  if (ec) throw Error("cannot read '" + path + "': " + ec.message());
  return n;
}

void read_bytes(const std::string& path, std::uint64_t offset, void* dst, std::size_t count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "'");
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(static_cast<char*>(dst), static_cast<std::streamsize>(count));
  if (!in || static_cast<std::size_t>(in.gcount()) != count) {
    throw Error("'" + path + "': truncated: " + std::to_string(count) + " bytes expected at byte " +
                std::to_string(offset));
  }
}

std::string read_text_file(const std::string& path) {
  const std::uint64_t n = file_size(path);
  std::string text;
  allocate_or_explain(static_cast<double>(n), "the text of '" + path + "'",
                      [&] { text.resize(static_cast<std::size_t>(n)); });
  if (n > 0) read_bytes(path, 0, text.data(), text.size());
  return text;
}

std::vector<std::string_view> split_fields(std::string_view line, std::string_view separators) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && separators.find(line[i]) != std::string_view::npos) ++i;
    std::size_t j = i;
    while (j < line.size() && separators.find(line[j]) == std::string_view::npos) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool theta_degrees_from_radians(double theta_rad, double* theta_deg) {
  return theta_degrees_from(theta_rad, AngleUnit::kRadians, theta_deg);
}

bool theta_degrees_from(double theta, AngleUnit unit, double* theta_deg) {
  double d = unit == AngleUnit::kRadians ? theta * kRadToDeg : theta;
  if (std::fabs(d - 90.0) <= 1e-9) d = 90.0;
  *theta_deg = d;
  return d <= 90.0;
}

SampleSink::SampleSink(Dataset* data, const DomainOptions& domain, ReadReport* report)
    : data_(data), domain_(domain), report_(report) {
  validate(domain_);
}

void SampleSink::drop_last() {
  Dataset& d = *data_;
  for (auto* v : {&d.theta_i, &d.phi_i, &d.theta_o, &d.phi_o, &d.lx, &d.ly, &d.lz, &d.vx, &d.vy,
                  &d.vz, &d.hx, &d.hy, &d.hz}) {
    v->pop_back();
  }
  for (int ch = 0; ch < d.channels; ++ch) {
    d.brdf[ch].pop_back();
    if (d.has_sigma) d.sigma[ch].pop_back();
  }
}

bool SampleSink::add(double ti, double pi, double to, double po, const double* values,
                     const double* sigmas) {
  ++report_->offered;
  if (ti > domain_.max_theta_deg || to > domain_.max_theta_deg) {
    ++report_->beyond_max_theta;
    return false;
  }
  data_->add_sample(ti, pi, to, po, values, sigmas);
  if (!domain_.exclude.empty()) {
    const Region r = classify_sample(*data_, data_->size() - 1);
    if (std::find(domain_.exclude.begin(), domain_.exclude.end(), r) != domain_.exclude.end()) {
      drop_last();
      ++report_->excluded_by_region;
      return false;
    }
  }
  if (in_domain_++ % domain_.subsample != 0) {
    drop_last();
    ++report_->skipped_by_subsample;
    return false;
  }
  for (int ch = 0; ch < data_->channels; ++ch) {
    if (values[ch] < 0.0) ++report_->negative_values;
  }
  return true;
}

bool SampleSink::add_directions(const Vec3<double>& l, const Vec3<double>& v, const double* values,
                                const double* sigmas) {
  if (l.z() <= 0.0 || v.z() <= 0.0) {
    ++report_->below_horizon;
    return false;
  }
  double ti, pi, to, po;
  degrees_from_direction(l, &ti, &pi);
  degrees_from_direction(v, &to, &po);
  return add(ti, pi, to, po, values, sigmas);
}

void SampleSink::finish(const std::string& path) {
  ReadReport& r = *report_;
  r.kept = data_->size();
  std::string rules;
  auto rule = [&](const std::string& text) { rules += (rules.empty() ? "" : "; ") + text; };
  if (domain_.max_theta_deg < 90.0) {
    rule("theta_i, theta_o <= " + format_sig(domain_.max_theta_deg) + " deg (" +
         count_text(r.beyond_max_theta) + " beyond)");
  }
  if (!domain_.exclude.empty()) {
    std::string names;
    for (Region g : domain_.exclude)
      names += (names.empty() ? "" : ", ") + std::string(region_name(g));
    rule(names + " excluded (" + count_text(r.excluded_by_region) + ")");
  }
  if (domain_.subsample > 1) {
    rule("one sample in " + count_text(domain_.subsample) + " of the rest (" +
         count_text(r.skipped_by_subsample) + " skipped)");
  }
  std::string skipped;
  if (r.unmeasured > 0) skipped += count_text(r.unmeasured) + " not measured";
  if (r.below_horizon > 0) {
    skipped += (skipped.empty() ? "" : ", ") + count_text(r.below_horizon) + " below the horizon";
  }
  r.domain = "fit domain: " + count_text(r.kept) + " of " + count_text(r.records) + " " +
             (r.format == "csv" || r.format == "alta" || r.format == "astm" ? "rows" : "cells") +
             " of " + path + " (" + r.format + ")" +
             (skipped.empty() ? "" : ", not kept: " + skipped) +
             (rules.empty() ? "" : "; " + rules);
  if (r.kept == 0)
    throw Error("'" + path + "': no sample left in the fit domain (" + r.domain + ")");
}

CsvAnnotateReport write_annotated_dataset_csv(const std::string& out_path, const Dataset& data,
                                              const ModelParams& model,
                                              const std::vector<std::string>& comment_lines) {
  CsvAnnotateReport rep;
  const bool rgb = data.channels == 3, model_rgb = model.channels == 3;
  static const char* kSuffix[3] = {"_r", "_g", "_b"};
  std::string header = "theta_i,phi_i,theta_o,phi_o";
  for (int c = 0; c < data.channels; ++c) header += std::string(",brdf") + (rgb ? kSuffix[c] : "");
  if (data.has_sigma) {
    for (int c = 0; c < data.channels; ++c)
      header += std::string(",sigma") + (rgb ? kSuffix[c] : "");
  }
  for (const char* col : {"intensity", "brdf_model"}) {
    for (int c = 0; c < model.channels; ++c)
      header += "," + std::string(col) + (model_rgb ? kSuffix[c] : "");
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (int c = 0; c < data.channels; ++c) {
      if (!std::isfinite(data.brdf[c][i])) {
        throw Error("'" + out_path + "': sample " + std::to_string(i) +
                    " is not finite; nothing written");
      }
      rep.negative_values += data.brdf[c][i] < 0.0;
    }
  }
  write_file_atomically(out_path, [&](std::ostream& os) {
    for (const std::string& c : comment_lines) os << "# " << c << "\n";
    os << header << "\n";
    std::string row;
    for (std::size_t i = 0; i < data.size(); ++i) {
      row = format_exact(data.theta_i[i]) + "," + format_exact(data.phi_i[i]) + "," +
            format_exact(data.theta_o[i]) + "," + format_exact(data.phi_o[i]);
      for (int c = 0; c < data.channels; ++c) row += "," + format_exact(data.brdf[c][i]);
      if (data.has_sigma) {
        for (int c = 0; c < data.channels; ++c) row += "," + format_exact(data.sigma[c][i]);
      }
      const auto in = intensity(model, data.light(i), data.view(i));
      const bool defined = data.lz[i] > 0.0;
      rep.undefined_brdf_rows += !defined;
      for (int c = 0; c < model.channels; ++c) {
        if (!std::isfinite(in[c]) ||
            (defined && !std::isfinite(brdf_from_intensity(in[c], data.lz[i])))) {
          throw Error("'" + out_path + "': the model's value at sample " + std::to_string(i + 1) +
                      " is not a finite number (intensity / cos theta_i overflows); nothing "
                      "written");
        }
      }
      for (int c = 0; c < model.channels; ++c) row += "," + format_exact(in[c]);
      for (int c = 0; c < model.channels; ++c) {
        row += ",";
        if (defined) row += format_exact(brdf_from_intensity(in[c], data.lz[i]));
      }
      os << row << "\n";
    }
  });
  rep.data_rows = data.size();
  return rep;
}

namespace {

// The reader of `format`, through the domain of `options`.
Dataset read_in_format(const std::string& path, SampleFormat format, const ReadOptions& options,
                       ReadReport* report) {
  ReadReport& rep = *report;
  Dataset data;
  switch (format) {
    case SampleFormat::kCsv: {
      CsvReadReport csv;
      Dataset all = read_samples_csv(path, &csv, options.threads, options.sha256);
      rep.sha256 = csv.sha256;
      rep.records = all.size();
      rep.warnings = csv.warnings;
      rep.comments = csv.comments;
      data.channels = all.channels;
      data.has_sigma = all.has_sigma;
      data.source = all.source;
      data.isotropic = all.isotropic;
      if (keeps_everything(options.domain)) {
        rep.offered = all.size();
        for (int ch = 0; ch < all.channels; ++ch) {
          for (double v : all.brdf[ch]) rep.negative_values += v < 0.0;
        }
        data = std::move(all);
        SampleSink sink(&data, options.domain, &rep);
        sink.finish(path);
        break;
      }
      data.reserve(all.size());
      SampleSink sink(&data, options.domain, &rep);
      std::array<double, kMaxChannels> v{}, s{};
      for (std::size_t i = 0; i < all.size(); ++i) {
        for (int ch = 0; ch < all.channels; ++ch) {
          v[ch] = all.brdf[ch][i];
          if (all.has_sigma) s[ch] = all.sigma[ch][i];
        }
        sink.add(all.theta_i[i], all.phi_i[i], all.theta_o[i], all.phi_o[i], v.data(),
                 all.has_sigma ? s.data() : nullptr);
      }
      sink.finish(path);
      break;
    }
    case SampleFormat::kUtia:
      data = is_openexr(path) ? read_utia_exr(path, options.encoding, options.domain, &rep)
                              : read_utia_bin(path, options.encoding, options.domain, &rep);
      break;
    case SampleFormat::kAlta:
      data = read_alta(path, options.domain, &rep, options.angles);
      break;
    case SampleFormat::kAstm:
      data = read_astm(path, options.domain, &rep, options.angles);
      break;
    case SampleFormat::kMerl:
      data = read_merl(path, options.domain, &rep);
      break;
    case SampleFormat::kMit:
      data = read_mit(path, options.domain, &rep);
      break;
    case SampleFormat::kRgl:
      data = read_rgl(path, options.domain, &rep);
      break;
  }
  return data;
}

}  // namespace

std::optional<MeasuredFunction> open_measured_function(const std::string& path,
                                                       const ReadOptions& options) {
  const SampleFormat format = format_of_file(path, options.format);
  if (format != SampleFormat::kRgl) return std::nullopt;
  std::shared_ptr<const RglFile> file;
  try {
    file = std::make_shared<const RglFile>(read_rgl_file(path));
  } catch (const OutOfMemory&) {
    throw;
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + format_mixup_hint(path, format));
  }
  MeasuredFunction f;
  f.format = "rgl";
  f.interpolation = "the RGL file's interpolation (its VNDF warp inverted, bilinear between nodes)";
  f.channels = 3;
  f.brdf = [file](const Vec3<double>& l, const Vec3<double>& v) { return rgl_brdf(*file, l, v); };
  return f;
}

Dataset read_dataset(const std::string& path, const ReadOptions& options, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  validate(options.domain);
  const SampleFormat format = format_of_file(path, options.format);
  rep.format = std::string(format_name(format));
  if (format != SampleFormat::kUtia && options.encoding != ValueEncoding::kLinear) {
    throw Error("--encoding srgb applies to UTIA tables only, not to " + rep.format + " files");
  }
  if (format != SampleFormat::kAlta && format != SampleFormat::kAstm &&
      options.angles != AngleUnit::kRadians) {
    throw Error(
        "--angles degrees applies to ALTA and ASTM files only, not to " + rep.format +
        " files, whose angles " +
        (format == SampleFormat::kCsv ? "are degrees already" : "come from the table's layout"));
  }
  Dataset data;
  try {
    data = read_in_format(path, format, options, &rep);
  } catch (const OutOfMemory&) {
    throw;
  } catch (const Error& e) {
    // A refusal that may be a mix-up of formats says what the file looks like.
    throw Error(std::string(e.what()) + format_mixup_hint(path, format));
  }
  if (data.source.empty()) data.source = path;
  if (options.sha256) {
    std::error_code ec;
    if (path == "-" || !std::filesystem::is_regular_file(path, ec)) {
      rep.sha256.clear();  // a stream's bytes are gone: nothing to tie to a file
    } else if (rep.sha256.empty()) {
      rep.sha256 = sha256_file_hex(path);  // a reader that does not hash as it reads
    }
  }

  if (data.isotropic) {
    rep.warnings.push_back(
        "'" + path + "' is isotropic (" + rep.format +
        "): only the azimuth difference was measured, so the scratch direction and the "
        "anisotropic models (takagi, ohira) cannot be identified from it");
  }
  return data;
}

}  // namespace anisofit
