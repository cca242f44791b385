// anisofit.eval: the model at many geometries, vectorised over numpy arrays, with the
// analytic parameter derivatives of brdf/model.h (the ones the fitter uses) on request.
#include <pybind11/stl.h>

#include <array>
#include <cmath>

#include "brdf/frame.h"
#include "brdf/model.h"
#include "brdf/params.h"
#include "brdf/units.h"
#include "core/angles.h"
#include "core/format.h"
#include "core/memory.h"
#include "python/common.h"

namespace anisofit::python {
namespace {

using namespace pybind11::literals;

// Column names of the Jacobian: the full parameter vector of brdf/model.h, per-channel
// parameters of an RGB model as name[channel] (the names FitResult.free uses).
std::vector<std::string> jacobian_columns(Lobe lobe, int channels) {
  std::vector<std::string> names(num_full_params(channels));
  for (const ParamSpec& spec : param_table(lobe)) {
    const std::string name(spec.name);
    if (!spec.per_channel) {
      names[spec.full_index] = name;
      continue;
    }
    for (int ch = 0; ch < channels; ++ch) {
      const int index = name == "ks"   ? index_ks(channels, ch)
                        : name == "kd" ? index_kd(channels, ch)
                                       : index_ka(channels, ch);
      names[index] = channels == 1 ? name : name + "[" + std::to_string(ch) + "]";
    }
  }
  return names;
}

// The angles broadcast against each other as numpy does, in degrees, checked as the command
// line checks --theta-i and friends (finite; polar angles in [0, 90] degrees).
struct Geometry {
  std::vector<py::ssize_t> shape;
  std::array<std::vector<double>, 4> deg;  // theta_i, phi_i, theta_o, phi_o
};

Geometry broadcast_geometry(const std::array<py::object, 4>& angles, bool degrees) {
  static const std::array<const char*, 4> kNames = {"theta_i", "phi_i", "theta_o", "phi_o"};
  py::module_ np = py::module_::import("numpy");
  std::array<py::array, 4> as_arrays;
  for (int k = 0; k < 4; ++k) {
    as_arrays[k] = float64_array(angles[k], kNames[k], "numbers or an array of numbers");
  }
  py::list broadcast;
  try {
    // Views (stride 0 where an axis is broadcast): nothing of the broadcast shape is made yet.
    broadcast = np.attr("broadcast_arrays")(as_arrays[0], as_arrays[1], as_arrays[2], as_arrays[3]);
  } catch (py::error_already_set&) {
    std::string shapes;
    for (int k = 0; k < 4; ++k) {
      shapes += std::string(k ? ", " : "") + kNames[k] + " " +
                std::string(py::str(as_arrays[k].attr("shape")));
    }
    throw Error("the angles cannot be broadcast to one shape (" + shapes + ")");
  }
  Geometry g;
  const auto first = py::reinterpret_borrow<py::array>(broadcast[0]);
  g.shape.assign(first.shape(), first.shape() + first.ndim());
  const auto n = static_cast<std::size_t>(first.size());
  allocate_or_explain(4.0 * static_cast<double>(n) * sizeof(double),
                      "the angles of " + std::to_string(n) + " geometries", [&] {
                        for (std::vector<double>& v : g.deg) v.resize(n);
                      });
  for (int k = 0; k < 4; ++k) {
    copy_elements(py::reinterpret_borrow<py::array>(broadcast[k]), g.deg[k].data());
    const double scale = degrees ? 1.0 : kRadToDeg;
    const bool polar = k % 2 == 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double given = g.deg[k][i];
      const double v = given * scale;
      if (!std::isfinite(v) || (polar && !(v >= 0.0 && v <= 90.0))) {
        throw Error(
            std::string(kNames[k]) + " at flat index " + std::to_string(i) + " is " +
            format_sig(given, 10) + (degrees ? " deg" : " rad") + ": " +
            (polar ? "polar angles must be in [0, 90] degrees" : "azimuths must be finite"));
      }
      g.deg[k][i] = v;
    }
  }
  return g;
}

std::vector<py::ssize_t> with_tail(std::vector<py::ssize_t> shape,
                                   std::initializer_list<py::ssize_t> tail) {
  shape.insert(shape.end(), tail.begin(), tail.end());
  return shape;
}

}  // namespace

py::tuple eval_model(const ModelParams& p, const py::object& theta_i, const py::object& phi_i,
                     const py::object& theta_o, const py::object& phi_o, bool degrees,
                     bool jacobian) {
  validate(p);  // a fitted model too: the one range of brdf/params.h
  const Geometry g = broadcast_geometry({theta_i, phi_i, theta_o, phi_o}, degrees);
  const std::size_t n = g.deg[0].size();
  const int channels = p.channels;
  const int np = num_full_params(channels);
  std::vector<double> brdf, in, jac;
  allocate_or_explain(
      static_cast<double>(n) * channels * (2 + (jacobian ? np : 0)) * sizeof(double),
      "the values of the model at " + std::to_string(n) + " geometries", [&] {
        brdf.resize(n * channels);
        in.resize(n * channels);
        jac.resize(jacobian ? n * channels * np : 0);
      });
  without_gil([&] {
    const std::vector<double> x = p.full_vector();
    for (std::size_t i = 0; i < n; ++i) {
      // The command line's eval: directions from degrees, intensity(), brdf = I / cos theta_i,
      // undefined (NaN here, null there) at theta_i = 90 deg.
      const Vec3<double> l = direction_from_degrees(g.deg[0][i], g.deg[1][i]);
      const Vec3<double> v = direction_from_degrees(g.deg[2][i], g.deg[3][i]);
      const std::array<double, kMaxChannels> value = intensity(p, l, v);
      const bool brdf_defined = g.deg[0][i] < 90.0;
      for (int ch = 0; ch < channels; ++ch) {
        in[i * channels + ch] = value[ch];
        brdf[i * channels + ch] = brdf_defined ? brdf_from_intensity(value[ch], l.z())
                                               : std::numeric_limits<double>::quiet_NaN();
        // NaN means undefined (theta_i = 90 deg) and nothing else: an overflow is an error.
        if (!std::isfinite(value[ch]) ||
            (brdf_defined && !std::isfinite(brdf[i * channels + ch]))) {
          throw Error("the model's value at flat index " + std::to_string(i) + " (theta_i " +
                      format_sig(g.deg[0][i], 10) +
                      " deg) is not a finite number: intensity / cos theta_i overflows");
        }
      }
      if (jacobian) {
        std::array<double, kMaxChannels> unused{};
        double* row = jac.data() + i * channels * np;
        model_intensity(p.lobe, channels, x.data(), l, v, unused.data(), row);
        // psi is given in degrees: d/d(psi deg) = d/d(psi rad) * pi / 180.
        for (int ch = 0; ch < channels; ++ch) row[ch * np + kIndexPsi] *= kDegToRad;
      }
    }
    return 0;
  });
  const auto value_shape = channels == 1 ? g.shape : with_tail(g.shape, {3});
  py::tuple out(jacobian ? 3 : 2);
  out[0] = owning_array(std::move(brdf), value_shape);
  out[1] = owning_array(std::move(in), value_shape);
  if (jacobian) {
    out[2] = owning_array(std::move(jac),
                          channels == 1 ? with_tail(g.shape, {np}) : with_tail(g.shape, {3, np}));
  }
  return out;
}

namespace {

py::tuple eval(const std::string& model, const py::object& params, const py::object& theta_i,
               const py::object& phi_i, const py::object& theta_o, const py::object& phi_o,
               bool degrees, bool jacobian) {
  const ModelParams p = params_from_mapping(member_from_name(model), params);
  return eval_model(p, theta_i, phi_i, theta_o, phi_o, degrees, jacobian);
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def("eval", &eval, "model"_a, "params"_a, "theta_i"_a, "phi_i"_a, "theta_o"_a, "phi_o"_a,
        py::kw_only(), "degrees"_a = true, "jacobian"_a = false,
        R"(The model at every geometry of the broadcast angle arrays.

model     a member of the family: "takagi", "ohira", "takagi-iso" (model T with b = a) or
          "lambert" (no lobe); FitResult.model of any fit.
params    dict of docs/models.md names -> value: a b c ks kd ka psi (takagi), p q r ks kd ka
          psi (ohira), a c ks kd ka (takagi-iso), kd ka (lambert), as param_names(model)
          lists them (FitResult.params of a fit of that member is one); psi in degrees;
          ks, kd, ka one value or three (r, g, b). Missing names take the table defaults, as
          the command line's --param does.
theta_i, phi_i, theta_o, phi_o
          light and view angles, numbers or arrays broadcast against each other as numpy
          does; degrees (radians with degrees=False, converted to degrees first). phi = 0
          along the scratches; polar angles in [0, 90].

Returns (brdf, intensity): arrays of the broadcast shape, with a last axis of 3 for an RGB
model. intensity = ka + kd cos(theta_i) + ks lobe; brdf = intensity / cos(theta_i) in 1/sr,
NaN at theta_i = 90 deg where it is undefined. The values are those of `anisofit eval`, bit
for bit.

With jacobian=True also the derivatives of the intensity with respect to the parameters, an
array of shape (..., P) (or (..., 3, P) for RGB) whose columns are jacobian_columns(model,
channels): the hand-written gradients the fitter uses, psi per degree.

Raises ValueError for an unknown model (the message lists the members) or parameter (one
the member lacks included), impossible parameters or parameters
outside the range of docs/models.md ("Parameter ranges"), angles out of range or NaN, shapes
that do not broadcast, or a BRDF that overflows a hair from grazing.)");
  m.def(
      "jacobian_columns",
      [](const std::string& model, int channels) {
        if (channels != 1 && channels != 3) {
          throw Error("channels must be 1 or 3, got " + std::to_string(channels));
        }
        return jacobian_columns(member_lobe(member_from_name(model)), channels);
      },
      "model"_a, "channels"_a = 1,
      R"(Names of the columns of eval(..., jacobian=True): the parameter vector of the model
(s1, s2, s3, psi, then ks, kd, ka per channel; "ks[1]" is the green ks of an RGB model).)");
  m.def(
      "param_names",
      [](const std::string& model) {
        std::vector<std::string> names;
        for (std::string_view name : member_param_names(member_from_name(model))) {
          names.emplace_back(name);
        }
        return names;
      },
      "model"_a,
      R"(The parameters of a member of the family, in the table's order: a b c ks kd ka psi
(takagi), p q r ks kd ka psi (ohira), a c ks kd ka (takagi-iso: b is a, no psi), kd ka
(lambert).)");
  m.def(
      "param_defaults",
      [](const std::string& model) {
        const FamilyMember member = member_from_name(model);
        py::dict out;
        for (std::string_view name : member_param_names(member)) {
          out[py::str(std::string(name))] = find_param(member_lobe(member), name)->default_value;
        }
        return out;
      },
      "model"_a,
      R"(The table default of every parameter of a member of the family (psi in degrees): the
values eval() takes for the names its params leave out.)");
}

}  // namespace anisofit::python
