#include "export/explorer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "brdf/ohira.h"
#include "core/format.h"

namespace anisofit {

namespace {

using Op = ShaderProgram::Op;

bool vector_result(Op op) {
  switch (op) {
    case Op::kInput:
    case Op::kVAdd:
    case Op::kVSub:
    case Op::kVScale:
    case Op::kCross:
    case Op::kNormalize:
    case Op::kVec3:
      return true;
    default:
      return false;
  }
}

// GLSL float literal that reads back to the same float.
std::string literal(double v) {
  std::string s = format_exact(v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

int ShaderProgram::input(const std::string& name) {
  statements_.push_back({name, true, Op::kInput, {}, 0.0});
  return static_cast<int>(statements_.size()) - 1;
}

int ShaderProgram::slider(const std::string& name, double min, double max, double value) {
  sliders_.push_back({name, min, max, value});
  statements_.push_back({name, false, Op::kParam, {}, 0.0});
  slider_statement_.push_back(static_cast<int>(statements_.size()) - 1);
  return static_cast<int>(statements_.size()) - 1;
}

int ShaderProgram::constant(double v) {
  statements_.push_back({"", false, Op::kConst, {}, v});
  return static_cast<int>(statements_.size()) - 1;
}

int ShaderProgram::op(Op o, std::vector<int> args, const std::string& name) {
  bool vec = vector_result(o);
  if (o == Op::kSelect) vec = statements_[args[1]].vector;
  const int index = static_cast<int>(statements_.size());
  statements_.push_back(
      {name.empty() ? "t" + std::to_string(index) : name, vec, o, std::move(args), 0.0});
  return index;
}

std::string ShaderProgram::glsl() const {
  auto ref = [&](int i) {
    const Statement& s = statements_[i];
    return s.op == Op::kConst ? literal(s.constant) : s.name;
  };
  std::string body;
  for (const Statement& s : statements_) {
    if (s.op == Op::kInput || s.op == Op::kParam || s.op == Op::kConst) continue;
    const auto& a = s.args;
    std::string e;
    switch (s.op) {
      case Op::kAdd:
      case Op::kVAdd:
        e = ref(a[0]) + " + " + ref(a[1]);
        break;
      case Op::kSub:
      case Op::kVSub:
        e = ref(a[0]) + " - " + ref(a[1]);
        break;
      case Op::kMul:
      case Op::kVScale:
        e = ref(a[0]) + " * " + ref(a[1]);
        break;
      case Op::kDiv:
        e = ref(a[0]) + " / " + ref(a[1]);
        break;
      case Op::kMax:
        e = "max(" + ref(a[0]) + ", " + ref(a[1]) + ")";
        break;
      case Op::kSqrt:
        e = "sqrt(" + ref(a[0]) + ")";
        break;
      case Op::kCos:
        e = "cos(" + ref(a[0]) + ")";
        break;
      case Op::kSin:
        e = "sin(" + ref(a[0]) + ")";
        break;
      case Op::kDot:
        e = "dot(" + ref(a[0]) + ", " + ref(a[1]) + ")";
        break;
      case Op::kCross:
        e = "cross(" + ref(a[0]) + ", " + ref(a[1]) + ")";
        break;
      case Op::kNormalize:
        e = "normalize(" + ref(a[0]) + ")";
        break;
      case Op::kLength:
        e = "length(" + ref(a[0]) + ")";
        break;
      case Op::kVec3:
        e = "vec3(" + ref(a[0]) + ", " + ref(a[1]) + ", " + ref(a[2]) + ")";
        break;
      case Op::kSelect:
        e = "(" + ref(a[0]) + " > 0.0) ? " + ref(a[1]) + " : " + ref(a[2]);
        break;
      default:
        assert(false);
    }
    body += "    " + std::string(s.vector ? "vec3 " : "float ") + s.name + " = " + e + ";\n";
  }
  return "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n" + body + "    return " +
         ref(result_) + ";\n}\n";
}

Vec3<double> ShaderProgram::evaluate(const Vec3<double>& l, const Vec3<double>& v,
                                     const Vec3<double>& n, const Vec3<double>& x,
                                     const Vec3<double>& y) const {
  std::vector<double> sv(statements_.size(), 0.0);
  std::vector<Vec3<double>> vv(statements_.size(), Vec3<double>::Zero());
  const Vec3<double> inputs[5] = {l, v, n, x, y};
  int next_input = 0;
  std::size_t next_slider = 0;
  for (std::size_t i = 0; i < statements_.size(); ++i) {
    const Statement& s = statements_[i];
    const auto& a = s.args;
    switch (s.op) {
      case Op::kInput:
        vv[i] = inputs[next_input++];
        break;
      case Op::kParam:
        sv[i] = sliders_[next_slider++].value;
        break;
      case Op::kConst:
        sv[i] = s.constant;
        break;
      case Op::kAdd:
        sv[i] = sv[a[0]] + sv[a[1]];
        break;
      case Op::kSub:
        sv[i] = sv[a[0]] - sv[a[1]];
        break;
      case Op::kMul:
        sv[i] = sv[a[0]] * sv[a[1]];
        break;
      case Op::kDiv:
        sv[i] = sv[a[0]] / sv[a[1]];
        break;
      case Op::kMax:
        sv[i] = std::max(sv[a[0]], sv[a[1]]);
        break;
      case Op::kSqrt:
        sv[i] = std::sqrt(sv[a[0]]);
        break;
      case Op::kCos:
        sv[i] = std::cos(sv[a[0]]);
        break;
      case Op::kSin:
        sv[i] = std::sin(sv[a[0]]);
        break;
      case Op::kVAdd:
        vv[i] = vv[a[0]] + vv[a[1]];
        break;
      case Op::kVSub:
        vv[i] = vv[a[0]] - vv[a[1]];
        break;
      case Op::kVScale:
        vv[i] = vv[a[0]] * sv[a[1]];
        break;
      case Op::kDot:
        sv[i] = vv[a[0]].dot(vv[a[1]]);
        break;
      case Op::kCross:
        vv[i] = vv[a[0]].cross(vv[a[1]]);
        break;
      case Op::kNormalize:
        vv[i] = vv[a[0]].normalized();
        break;
      case Op::kLength:
        sv[i] = vv[a[0]].norm();
        break;
      case Op::kVec3:
        vv[i] = Vec3<double>(sv[a[0]], sv[a[1]], sv[a[2]]);
        break;
      case Op::kSelect:
        if (s.vector) {
          vv[i] = sv[a[0]] > 0.0 ? vv[a[1]] : vv[a[2]];
        } else {
          sv[i] = sv[a[0]] > 0.0 ? sv[a[1]] : sv[a[2]];
        }
        break;
    }
  }
  return vv[result_];
}

ShaderProgram explorer_program(const ModelParams& params) {
  ShaderProgram p;
  const int L = p.input("L"), V = p.input("V"), N = p.input("N"), X = p.input("X"),
            Y = p.input("Y");
  const bool takagi = params.lobe == Lobe::kTakagi;
  auto range = [](double v) { return std::max(1.0, 4.0 * v); };
  const int s1 = p.slider(takagi ? "a" : "p", 0.001, range(params.s1), params.s1);
  const int s2 = p.slider(takagi ? "b" : "q", 0.001, range(params.s2), params.s2);
  const int s3 = p.slider(takagi ? "c" : "r", 0.001, range(params.s3), params.s3);
  const int psi_deg = p.slider("psi", -90.0, 90.0, params.psi * kRadToDeg);
  const bool rgb = params.channels == 3;
  static const char* kSuffix[3] = {"_r", "_g", "_b"};
  int ks[3], kd[3];
  for (int c = 0; c < (rgb ? 3 : 1); ++c) {
    const std::string s = rgb ? kSuffix[c] : "";
    ks[c] = p.slider("ks" + s, 0.0, range(params.ks[c]), params.ks[c]);
    kd[c] = p.slider("kd" + s, 0.0, std::max(1.0, params.kd[c]), params.kd[c]);
  }
  if (!rgb) ks[1] = ks[2] = ks[0], kd[1] = kd[2] = kd[0];
  using O = ShaderProgram::Op;
  const int zero = p.constant(0.0), two = p.constant(2.0);
  const int psi = p.op(O::kMul, {psi_deg, p.constant(kPi / 180.0)}, "psi_rad");
  const int m = p.op(
      O::kVAdd,
      {p.op(O::kVScale, {X, p.op(O::kCos, {psi})}), p.op(O::kVScale, {Y, p.op(O::kSin, {psi})})},
      "M");
  const int nl = p.op(O::kDot, {N, L}, "NdotL"), nv = p.op(O::kDot, {N, V}, "NdotV");
  int x1, x2, x3;
  if (takagi) {
    const int h = p.op(O::kNormalize, {p.op(O::kVAdd, {L, V})}, "H");
    x1 = p.op(O::kDot, {h, m}, "hu");
    x2 = p.op(O::kDot, {h, p.op(O::kCross, {N, m}, "Mv")}, "hv");
    x3 = p.op(O::kDot, {h, N}, "hw");
  } else {
    // W = 2 (N.L) N - L; U = M projected perpendicular to W (N's projection when that
    // vanishes, the singular frame of brdf/ohira.h); V_O = W x U.
    const int w = p.op(O::kVSub, {p.op(O::kVScale, {N, p.op(O::kMul, {two, nl})}), L}, "W");
    const int mp = p.op(O::kVSub, {m, p.op(O::kVScale, {w, p.op(O::kDot, {m, w})})}, "m");
    const int np = p.op(O::kVSub, {N, p.op(O::kVScale, {w, p.op(O::kDot, {N, w})})}, "n");
    const int mlen = p.op(O::kLength, {mp}, "m_len");
    const int singular = p.op(O::kSub, {p.constant(kOhiraSingularFrame), mlen});
    const int u =
        p.op(O::kSelect, {singular, p.op(O::kNormalize, {np}), p.op(O::kNormalize, {mp})}, "U");
    const int vo = p.op(O::kCross, {w, u}, "VO");
    x1 = p.op(O::kDot, {V, u}, "vu");
    x2 = p.op(O::kDot, {V, vo}, "vv");
    x3 = p.op(O::kDot, {V, w}, "vw");
  }
  // chord = 2 (x3/s3) / ((x1/s1)^2 + (x2/s2)^2 + (x3/s3)^2) for x3 > 0, else 0.
  auto sq = [&](int a, int s) {
    const int q = p.op(O::kDiv, {a, s});
    return p.op(O::kMul, {q, q});
  };
  const int d = p.op(O::kAdd, {p.op(O::kAdd, {sq(x1, s1), sq(x2, s2)}), sq(x3, s3)}, "D");
  const int chord_pos = p.op(O::kDiv, {p.op(O::kMul, {two, p.op(O::kDiv, {x3, s3})}), d});
  const int lobe = p.op(O::kSelect, {x3, chord_pos, zero}, "lobe");
  const int lit =
      p.op(O::kSelect, {nl, p.op(O::kSelect, {nv, p.constant(1.0), zero}), zero}, "lit");
  const int per_cos =
      p.op(O::kDiv, {lobe, p.op(O::kMax, {nl, p.constant(1e-30)})}, "lobe_over_cos");
  int f[3];
  for (int c = 0; c < 3; ++c) {
    f[c] = p.op(O::kMul, {lit, p.op(O::kAdd, {kd[c], p.op(O::kMul, {ks[c], per_cos})})},
                std::string("f") + "rgb"[c]);
  }
  p.set_result(p.op(O::kVec3, {f[0], f[1], f[2]}, "f"));
  return p;
}

std::string explorer_brdf_file(const ModelParams& params,
                               const std::vector<std::string>& comments) {
  const ShaderProgram p = explorer_program(params);
  // The shader computes in 32-bit floats: every slider, and the peak the model reaches, must
  // be one (ka is not part of the shader).
  ModelParams shaded = params;
  shaded.ka = {0.0, 0.0, 0.0};
  const double f = std::numeric_limits<float>::max();
  for (const ShaderProgram::Slider& s : p.sliders()) {
    const double top = std::max({std::fabs(s.min), std::fabs(s.max), std::fabs(s.value)});
    require_representable(shaded, top, "the top of the shader's slider " + s.name, "", f,
                          "a 32-bit float");
  }
  double peak = 0.0;
  for (int c = 0; c < params.channels; ++c)
    peak = std::max(peak, params.kd[c] + 2.0 * params.ks[c] * params.s3);
  require_representable(shaded, peak, "the model's peak intensity, kd + 2 ks c,", "", f,
                        "the shader's 32-bit floats");
  std::string out = "analytic\n\n";
  for (const std::string& c : comments) out += "# " + c + "\n";
  out += "\n::begin parameters\n";
  for (const ShaderProgram::Slider& s : p.sliders()) {
    out += "float " + s.name + " " + format_exact(s.min) + " " + format_exact(s.max) + " " +
           format_exact(s.value) + "\n";
  }
  out += "::end parameters\n\n::begin shader\n\n" + p.glsl() + "\n::end shader\n";
  return out;
}

}  // namespace anisofit
