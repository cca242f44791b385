#include "brdf/params.h"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "brdf/family.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

std::vector<ParamSpec> make_table(Lobe lobe) {
  const bool t = lobe == Lobe::kTakagi;
  return {
      {shape_param_name(lobe, 0),
       t ? "facet-ellipsoid semi-axis along the scratches (a/c: tangent of the lobe half-width "
           "along them)"
         : "intensity-ellipsoid semi-axis along U (the scratch direction projected "
           "perpendicular to the mirror direction)",
       "", Domain::kPositive, 0.1, false, kIndexS1},
      {shape_param_name(lobe, 1),
       t ? "facet-ellipsoid semi-axis across the scratches (b/c: tangent of the lobe "
           "half-width across them)"
         : "intensity-ellipsoid semi-axis along V_O = W x U",
       "", Domain::kPositive, 0.3, false, kIndexS2},
      {shape_param_name(lobe, 2),
       t ? "facet-ellipsoid semi-axis along the normal (peak lobe 2c)"
         : "intensity-ellipsoid semi-axis along the mirror direction (peak lobe 2r)",
       "", Domain::kPositive, 1.0, false, kIndexS3},
      {"ks", "specular coefficient (the paper's k), per channel", "", Domain::kNonNegative, 1.0,
       true, kIndexKs},
      {"kd", "diffuse coefficient (the paper's a), per channel", "", Domain::kNonNegative, 0.0,
       true, kIndexKd},
      {"ka", "ambient term (the paper's d; a scene hack, not part of a BRDF), per channel", "",
       Domain::kAnyReal, 0.0, true, kIndexKa},
      {"psi", "rotation of the scratch direction about the normal", "deg", Domain::kAnyReal, 0.0,
       false, kIndexPsi},
  };
}

double parse_number(std::string_view text, std::string_view name) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (end - begin > 1 && *begin == '+' && begin[1] != '-') ++begin;  // from_chars takes no '+'
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range && ptr == end) {
    throw Error("parameter '" + std::string(name) + "': '" + std::string(text) +
                "' is out of the range of a double");
  }
  if (ec != std::errc() || ptr != end || text.empty() || begin == end) {
    throw Error("parameter '" + std::string(name) + "': '" + std::string(text) +
                "' is not a number");
  }
  return value;
}

}  // namespace

const std::vector<ParamSpec>& param_table(Lobe lobe) {
  static const std::vector<ParamSpec> takagi = make_table(Lobe::kTakagi);
  static const std::vector<ParamSpec> ohira = make_table(Lobe::kOhira);
  return lobe == Lobe::kTakagi ? takagi : ohira;
}

const ParamSpec* find_param(Lobe lobe, std::string_view name) {
  for (const ParamSpec& spec : param_table(lobe)) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string_view lobe_name(Lobe lobe) { return lobe == Lobe::kTakagi ? "takagi" : "ohira"; }

Lobe lobe_from_name(std::string_view name) {
  if (name == "takagi") return Lobe::kTakagi;
  if (name == "ohira") return Lobe::kOhira;
  throw Error("unknown model '" + std::string(name) + "' (expected takagi or ohira)");
}

ModelParams ModelParams::defaults(Lobe lobe) {
  ModelParams p;
  p.lobe = lobe;
  for (const ParamSpec& spec : param_table(lobe)) {
    for (int ch = 0; ch < kMaxChannels; ++ch) p.set(spec.name, ch, spec.default_value);
  }
  return p;
}

std::vector<double> ModelParams::full_vector() const {
  std::vector<double> x(num_full_params(channels));
  x[kIndexS1] = s1, x[kIndexS2] = s2, x[kIndexS3] = s3, x[kIndexPsi] = psi;
  for (int ch = 0; ch < channels; ++ch) {
    x[index_ks(channels, ch)] = ks[ch];
    x[index_kd(channels, ch)] = kd[ch];
    x[index_ka(channels, ch)] = ka[ch];
  }
  return x;
}

ModelParams ModelParams::from_full_vector(Lobe lobe, int channels, const double* x) {
  ModelParams p;
  p.lobe = lobe;
  p.channels = channels;
  p.s1 = x[kIndexS1], p.s2 = x[kIndexS2], p.s3 = x[kIndexS3], p.psi = x[kIndexPsi];
  for (int ch = 0; ch < channels; ++ch) {
    p.ks[ch] = x[index_ks(channels, ch)];
    p.kd[ch] = x[index_kd(channels, ch)];
    p.ka[ch] = x[index_ka(channels, ch)];
  }
  return p;
}

double ModelParams::get(std::string_view name, int channel) const {
  const ParamSpec* spec = find_param(lobe, name);
  if (spec == nullptr) throw Error("unknown parameter '" + std::string(name) + "'");
  switch (spec->full_index) {
    case kIndexS1:
      return s1;
    case kIndexS2:
      return s2;
    case kIndexS3:
      return s3;
    case kIndexPsi:
      return psi * kRadToDeg;
    case kIndexKs:
      return ks[channel];
    case kIndexKd:
      return kd[channel];
    case kIndexKa:
      break;
  }
  return ka[channel];
}

void ModelParams::set(std::string_view name, int channel, double value) {
  const ParamSpec* spec = find_param(lobe, name);
  if (spec == nullptr) throw Error("unknown parameter '" + std::string(name) + "'");
  switch (spec->full_index) {
    case kIndexS1:
      s1 = value;
      break;
    case kIndexS2:
      s2 = value;
      break;
    case kIndexS3:
      s3 = value;
      break;
    case kIndexPsi:
      psi = value * kDegToRad;
      break;
    case kIndexKs:
      ks[channel] = value;
      break;
    case kIndexKd:
      kd[channel] = value;
      break;
    case kIndexKa:
      ka[channel] = value;
      break;
  }
}

ModelParams params_from_assignments(Lobe lobe, const std::vector<std::string>& assignments) {
  ModelParams p = ModelParams::defaults(lobe);
  std::set<std::string> seen;
  std::vector<std::pair<const ParamSpec*, std::vector<double>>> given;
  int channels = 1;
  for (const std::string& item : assignments) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw Error("parameter '" + item + "': expected name=value");
    }
    const std::string name = item.substr(0, eq);
    const ParamSpec* spec = find_param(lobe, name);
    if (spec == nullptr) {
      std::string names;
      for (const ParamSpec& s : param_table(lobe))
        names += std::string(names.empty() ? "" : " ") + std::string(s.name);
      throw Error("unknown parameter '" + name + "' for model " + std::string(lobe_name(lobe)) +
                  " (expected one of: " + names + ")");
    }
    if (!seen.insert(name).second) throw Error("parameter '" + name + "' given twice");
    std::vector<double> values;
    std::string_view rest(item);
    rest.remove_prefix(eq + 1);
    while (true) {
      const auto comma = rest.find(',');
      values.push_back(parse_number(rest.substr(0, comma), name));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (values.size() != 1 && !(spec->per_channel && values.size() == 3)) {
      throw Error("parameter '" + name + "': expected " +
                  (spec->per_channel ? std::string("1 or 3 values (r,g,b)")
                                     : std::string("a single value")) +
                  ", got " + std::to_string(values.size()));
    }
    if (values.size() == 3) channels = 3;
    given.emplace_back(spec, std::move(values));
  }
  p.channels = channels;
  for (const auto& [spec, values] : given) {
    for (int ch = 0; ch < kMaxChannels; ++ch) {
      p.set(spec->name, ch, values.size() == 1 ? values[0] : values[ch]);
    }
  }
  validate(p);
  return p;
}

void validate(const ModelParams& params) {
  if (params.channels != 1 && params.channels != 3) {
    throw Error("channel count must be 1 or 3, got " + std::to_string(params.channels));
  }
  const std::vector<ParamSpec>& table = param_table(params.lobe);
  const auto label = [&](const ParamSpec& spec, int ch) {
    std::string text = "parameter '" + std::string(spec.name) + "'";
    if (spec.per_channel && params.channels > 1) text += " (channel " + std::to_string(ch) + ")";
    return text;
  };
  for (const ParamSpec& spec : table) {
    const int n = spec.per_channel ? params.channels : 1;
    for (int ch = 0; ch < n; ++ch) {
      const double v = params.get(spec.name, ch);
      if (!std::isfinite(v))
        throw Error(label(spec, ch) + " must be finite, got " + format_sig(v, 10));
      if (spec.domain == Domain::kPositive && !(v > 0.0)) {
        throw Error(label(spec, ch) + " must be > 0, got " + format_sig(v, 10));
      }
      if (spec.domain == Domain::kNonNegative && !(v >= 0.0)) {
        throw Error(label(spec, ch) + " must be >= 0, got " + format_sig(v, 10));
      }
    }
  }
  // The range of docs/models.md, "Parameter ranges" (params.h).
  const std::string range_note = " (docs/models.md, \"Parameter ranges\")";
  const ParamSpec& s1 = table[0];
  const ParamSpec& s2 = table[1];
  const ParamSpec& s3 = table[2];
  for (const ParamSpec* spec : {&s1, &s2, &s3}) {
    const double v = params.get(spec->name);
    if (v < kMinSemiAxis || v > kMaxSemiAxis) {
      throw Error(label(*spec, 0) + " must be within [" + format_sig(kMinSemiAxis) + ", " +
                  format_sig(kMaxSemiAxis) + "], got " + format_sig(v, 10) + range_note);
    }
  }
  for (const ParamSpec* spec : {&s1, &s2}) {
    const double ratio = params.get(spec->name) / params.s3;
    if (ratio < 1.0 / kMaxShapeRatio || ratio > kMaxShapeRatio) {
      throw Error("the shape ratio " + std::string(spec->name) + "/" + std::string(s3.name) +
                  " = " + format_sig(ratio, 10) + " must be within [" +
                  format_sig(1.0 / kMaxShapeRatio) + ", " + format_sig(kMaxShapeRatio) +
                  "]: the lobe of a shape beyond it is not computed to double precision" +
                  range_note);
    }
  }
  for (int ch = 0; ch < params.channels; ++ch) {
    const std::string channel = params.channels > 1 ? " (channel " + std::to_string(ch) + ")" : "";
    const double scale = params.ks[ch] * params.s3;
    if (scale > kMaxCoefficient) {
      throw Error("ks" + channel + " times " + std::string(s3.name) + " (" +
                  format_sig(params.ks[ch], 10) + " x " + format_sig(params.s3, 10) +
                  ") must be at most " + format_sig(kMaxCoefficient) +
                  ", so that the intensity (up to ka + kd + 2 ks " + std::string(s3.name) +
                  ") stays finite" + range_note);
    }
    const std::string limit = format_sig(kMaxCoefficient);
    if (params.kd[ch] > kMaxCoefficient) {
      throw Error(label(table[4], ch) + " must be within [0, " + limit + "], got " +
                  format_sig(params.kd[ch], 10) + range_note);
    }
    if (std::fabs(params.ka[ch]) > kMaxCoefficient) {
      throw Error(label(table[5], ch) + " must be within [-" + limit + ", " + limit + "], got " +
                  format_sig(params.ka[ch], 10) + range_note);
    }
  }
}

std::string largest_term(const ModelParams& params) {
  const std::vector<ParamSpec>& table = param_table(params.lobe);
  const std::string scale(table[2].name);
  std::string name;
  double largest = -1.0;
  for (int ch = 0; ch < params.channels; ++ch) {
    const std::string channel = params.channels > 1 ? " (channel " + std::to_string(ch) + ")" : "";
    const double lobe = 2.0 * params.ks[ch] * params.s3;
    if (lobe > largest) {
      largest = lobe;
      name = "ks" + channel + " times " + scale + " (" + format_sig(params.ks[ch], 10) + " x " +
             format_sig(params.s3, 10) + ")";
    }
    if (params.kd[ch] > largest) {
      largest = params.kd[ch];
      name = "kd" + channel + " (" + format_sig(params.kd[ch], 10) + ")";
    }
    if (std::fabs(params.ka[ch]) > largest) {
      largest = std::fabs(params.ka[ch]);
      name = "ka" + channel + " (" + format_sig(params.ka[ch], 10) + ")";
    }
  }
  return name;
}

void require_representable(const ModelParams& params, double value, const std::string& what,
                           const std::string& where, double limit, const std::string& output) {
  if (std::isfinite(value) && std::fabs(value) <= limit) return;
  if (!std::isfinite(value)) {
    throw Error(what + " is not a finite number" + where + ": " + largest_term(params) +
                " is too large");
  }
  throw Error(what + where + " is " + format_sig(value) + ", more than " + output + " holds (" +
              format_sig(limit) + "): " + largest_term(params) + " is too large");
}

bool has_lobe(const ModelParams& p) {
  for (int c = 0; c < p.channels; ++c) {
    if (p.ks[c] != 0.0) return true;
  }
  return false;
}

std::vector<std::string> domain_warnings(const ModelParams& p) {
  std::vector<std::string> w;
  if (p.lobe == Lobe::kTakagi) {
    if (p.s1 > p.s2) {
      w.push_back(
          "a > b (" + format_sig(p.s1, 10) + " > " + format_sig(p.s2, 10) +
          "): outside the paper's domain a <= b; the same surface is a <-> b with psi + 90");
    }
    if (p.s2 > p.s3)
      w.push_back("b > c (" + format_sig(p.s2, 10) + " > " + format_sig(p.s3, 10) +
                  "): outside the paper's domain b <= c");
    if (p.s1 > p.s3)
      w.push_back("a > c (" + format_sig(p.s1, 10) + " > " + format_sig(p.s3, 10) +
                  "): outside the paper's domain a <= c");
  } else {
    if (p.s1 == p.s2) w.push_back("p = q: the paper's domain asks p != q (the lobe is isotropic)");
    if (!(p.s1 < p.s3)) w.push_back("p >= r: outside the paper's domain p < r");
    if (!(p.s2 < p.s3)) w.push_back("q >= r: outside the paper's domain q < r");
  }
  return w;
}

ModelParams in_unit_gauge(ModelParams p) {
  if (!(p.s3 > 0.0) || p.s3 == 1.0) return p;
  for (int c = 0; c < kMaxChannels; ++c) p.ks[c] *= p.s3;
  p.s1 /= p.s3, p.s2 /= p.s3, p.s3 = 1.0;
  return p;
}

std::array<double, kMaxChannels> intensity(const ModelParams& params, const Vec3<double>& l,
                                           const Vec3<double>& v) {
  const std::vector<double> x = params.full_vector();
  std::array<double, kMaxChannels> out{0.0, 0.0, 0.0};
  model_intensity(params.lobe, params.channels, x.data(), l, v, out.data());
  return out;
}

}  // namespace anisofit
