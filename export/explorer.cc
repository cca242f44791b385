#include "export/explorer.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "brdf/family.h"
#include "brdf/lobe_kernel.h"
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

// The shader's arithmetic as a number type for the lobe kernels (brdf/lobe_kernel.h): each
// operation on a ShaderValue records a statement of the program, so that the shader's lobe is
// the kernels' arithmetic, operation for operation. A constant is kept as its value until an
// operation with a recorded value needs it (and arithmetic between constants is folded).
struct ShaderValue {
  ShaderProgram* program = nullptr;  // null: a constant not yet recorded
  int index = -1;
  double value = 0.0;

  bool is_constant(double c) const { return program == nullptr && value == c; }
};

// True where `positive` > 0, as the program's kSelect reads its first argument.
struct ShaderMask {
  ShaderValue positive;
};

ShaderValue recorded(ShaderProgram* p, int index) { return {p, index, 0.0}; }

int index_in(ShaderProgram* p, const ShaderValue& v) {
  return v.program != nullptr ? v.index : p->constant(v.value);
}

template <class Fold>
ShaderValue binary(Op op, const ShaderValue& a, const ShaderValue& b, Fold fold) {
  ShaderProgram* p = a.program != nullptr ? a.program : b.program;
  if (p == nullptr) return {nullptr, -1, fold(a.value, b.value)};
  return recorded(p, p->op(op, {index_in(p, a), index_in(p, b)}));
}

ShaderValue operator+(const ShaderValue& a, const ShaderValue& b) {
  if (a.is_constant(0.0)) return b;
  if (b.is_constant(0.0)) return a;
  return binary(Op::kAdd, a, b, [](double x, double y) { return x + y; });
}
ShaderValue operator-(const ShaderValue& a, const ShaderValue& b) {
  if (b.is_constant(0.0)) return a;
  return binary(Op::kSub, a, b, [](double x, double y) { return x - y; });
}
ShaderValue operator-(const ShaderValue& a) { return ShaderValue{} - a; }
ShaderValue operator*(const ShaderValue& a, const ShaderValue& b) {
  if (a.is_constant(1.0)) return b;
  if (b.is_constant(1.0)) return a;
  return binary(Op::kMul, a, b, [](double x, double y) { return x * y; });
}
ShaderValue operator/(const ShaderValue& a, const ShaderValue& b) {
  return binary(Op::kDiv, a, b, [](double x, double y) { return x / y; });
}
ShaderMask operator>(const ShaderValue& a, const ShaderValue& b) { return {a - b}; }
ShaderMask operator<(const ShaderValue& a, const ShaderValue& b) { return {b - a}; }

}  // namespace

template <>
struct LobeMath<ShaderValue> {
  static ShaderValue constant(double c) { return {nullptr, -1, c}; }
  static ShaderValue select(const ShaderMask& mask, const ShaderValue& if_true,
                            const ShaderValue& if_false) {
    ShaderProgram* p = mask.positive.program;
    if (p == nullptr) return mask.positive.value > 0.0 ? if_true : if_false;
    return recorded(p, p->op(Op::kSelect, {index_in(p, mask.positive), index_in(p, if_true),
                                           index_in(p, if_false)}));
  }
  static ShaderValue sqrt(const ShaderValue& x) {
    if (x.program == nullptr) return {nullptr, -1, std::sqrt(x.value)};
    return recorded(x.program, x.program->op(Op::kSqrt, {x.index}));
  }
};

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
  auto axis = [&](int i) { return std::string(shape_param_name(params.lobe, i)); };
  const int s1 = p.slider(axis(0), 0.001, range(params.s1), params.s1);
  const int s2 = p.slider(axis(1), 0.001, range(params.s2), params.s2);
  const int s3 = p.slider(axis(2), 0.001, range(params.s3), params.s3);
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
  const int zero = p.constant(0.0);
  const int psi = p.op(O::kMul, {psi_deg, p.constant(kPi / 180.0)}, "psi_rad");
  const ShaderValue cos_psi = recorded(&p, p.op(O::kCos, {psi}, "cos_psi"));
  const ShaderValue sin_psi = recorded(&p, p.op(O::kSin, {psi}, "sin_psi"));
  const int nl = p.op(O::kDot, {N, L}, "NdotL"), nv = p.op(O::kDot, {N, V}, "NdotV");
  // The components in the local frame (X, Y, N) that the kernels read.
  auto local = [&](int vec, const std::string& name) {
    return std::array<ShaderValue, 3>{recorded(&p, p.op(O::kDot, {vec, X}, name + "x")),
                                      recorded(&p, p.op(O::kDot, {vec, Y}, name + "y")),
                                      recorded(&p, p.op(O::kDot, {vec, N}, name + "z"))};
  };
  auto reciprocal = [&](int slider, const std::string& name) {
    return recorded(&p, p.op(O::kDiv, {p.constant(1.0), slider}, name));
  };
  const ShaderValue inv_s1 = reciprocal(s1, "inv_s1"), inv_s2 = reciprocal(s2, "inv_s2"),
                    inv_s3 = reciprocal(s3, "inv_s3");
  ShaderValue lobe_value;
  if (takagi) {
    const auto h = local(p.op(O::kNormalize, {p.op(O::kVAdd, {L, V})}, "H"), "h");
    lobe_value = takagi_kernel<ShaderValue, false>(h[0], h[1], h[2], inv_s1, inv_s2, inv_s3,
                                                   cos_psi, sin_psi, nullptr);
  } else {
    const auto l = local(L, "l"), v = local(V, "v");
    lobe_value = ohira_kernel<ShaderValue, false>(l[0], l[1], l[2], v[0], v[1], v[2], inv_s1,
                                                  inv_s2, inv_s3, cos_psi, sin_psi, nullptr);
  }
  const int lobe = lobe_value.index;
  p.rename(lobe, "lobe");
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
