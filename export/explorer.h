// Disney BRDF Explorer files (.brdf): the model as GLSL with its parameters as sliders, so a
// user compares a fit interactively with the models they know.
//
// The model is built once as a small straight-line program (ShaderProgram: statements over
// the shader's inputs L, V, N, X, Y and the sliders); its lobe is recorded from the lobe
// kernels of brdf/lobe_kernel.h, the arithmetic the fitter evaluates. The same program is printed
// as GLSL and evaluated in C++, so a test checks the shader's expression against the model of brdf/
// without a GPU, and compiles the GLSL with glslangValidator.
//
// The shader returns the BRDF (1/sr) as BRDF Explorer expects,
//   f = kd + ks lobe(L, V) / (N.L)    for N.L > 0 and N.V > 0, else 0,
// i.e. the intensity of docs/models.md over cos theta_i; ka (a scene term, not part of a
// BRDF) is not exported. The scratch direction is M = cos(psi) X + sin(psi) Y, psi a slider
// in degrees.
#pragma once

#include <string>
#include <vector>

#include "brdf/frame.h"
#include "brdf/params.h"

namespace anisofit {

class ShaderProgram {
 public:
  enum class Op {
    kInput,
    kParam,
    kConst,
    kAdd,
    kSub,
    kMul,
    kDiv,
    kMax,
    kSqrt,
    kCos,
    kSin,
    kVAdd,
    kVSub,
    kVScale,
    kDot,
    kCross,
    kNormalize,
    kLength,
    kVec3,
    kSelect
  };
  struct Statement {
    std::string name;
    bool vector = false;
    Op op = Op::kConst;
    std::vector<int> args;  // indices of earlier statements
    double constant = 0.0;  // kConst
  };
  struct Slider {
    std::string name;
    double min = 0.0, max = 1.0, value = 0.0;
  };

  // Inputs (in order L, V, N, X, Y), sliders and statements; each returns its index.
  int input(const std::string& name);
  int slider(const std::string& name, double min, double max, double value);
  int constant(double v);
  int op(Op op, std::vector<int> args, const std::string& name = "");
  void set_result(int index) { result_ = index; }
  // Names statement `index` (an operation's) in the GLSL.
  void rename(int index, const std::string& name) { statements_[index].name = name; }

  const std::vector<Slider>& sliders() const { return sliders_; }
  const std::vector<Statement>& statements() const { return statements_; }

  // The GLSL function vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y); sliders are
  // uniforms declared by BRDF Explorer (declare them yourself to compile it elsewhere).
  std::string glsl() const;
  // The same program in double precision at the sliders' values.
  Vec3<double> evaluate(const Vec3<double>& l, const Vec3<double>& v, const Vec3<double>& n,
                        const Vec3<double>& x, const Vec3<double>& y) const;

 private:
  std::vector<Statement> statements_;
  std::vector<Slider> sliders_;
  std::vector<int> slider_statement_;
  int result_ = -1;
};

// The program of a model (takagi or ohira lobe; a model without lobe is ks = 0).
ShaderProgram explorer_program(const ModelParams& params);

// The .brdf file text: "analytic", comment lines (`comments`, each prefixed "# "), the
// parameters block (one float slider each) and the shader block.
std::string explorer_brdf_file(const ModelParams& params, const std::vector<std::string>& comments);

}  // namespace anisofit
