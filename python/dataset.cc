// anisofit.Dataset, anisofit.load and anisofit.synth: samples from numpy arrays, from any
// file the command line reads, or from a model under a synthetic design.
#include <pybind11/stl.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include "core/format.h"
#include "io/csv.h"
#include "io/formats.h"
#include "python/common.h"
#include "python/interrupt.h"
#include "samples/synthetic.h"

namespace anisofit::python {
namespace {

using namespace pybind11::literals;
// The arrays are read where they are, through their strides: a view numpy could not copy
// (np.broadcast_to of a huge shape) is read as it is or refused, never copied whole.
py::array as_doubles(const py::handle& values, const char* name) {
  return float64_array(values, name, "an array of numbers");
}

std::string shape_text(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    text += (d ? ", " : "") + std::to_string(a.shape(d)) + (a.ndim() == 1 ? "," : "");
  }
  return text + ")";
}

// A Dataset from arrays, refusing what the sample file reader refuses (docs/sample-format.md):
// NaN or infinite values, theta outside [0, 90] degrees, sigma <= 0.
DatasetPtr dataset_from_arrays(const py::object& theta_i, const py::object& phi_i,
                               const py::object& theta_o, const py::object& phi_o,
                               const py::object& brdf, const py::object& sigma,
                               const std::string& source) {
  static const std::array<const char*, 4> kNames = {"theta_i", "phi_i", "theta_o", "phi_o"};
  const std::array<py::array, 4> angles = {
      as_doubles(theta_i, kNames[0]), as_doubles(phi_i, kNames[1]), as_doubles(theta_o, kNames[2]),
      as_doubles(phi_o, kNames[3])};
  const py::array values = as_doubles(brdf, "brdf");
  const py::ssize_t n = angles[0].ndim() == 1 ? angles[0].shape(0) : -1;
  for (int k = 0; k < 4; ++k) {
    if (angles[k].ndim() != 1 || angles[k].shape(0) != n) {
      throw Error(std::string(kNames[k]) + " has shape " + shape_text(angles[k]) +
                  ": the four angle arrays must be one-dimensional and of the same length" +
                  (n >= 0 ? " (theta_i has " + std::to_string(n) + ")" : std::string()));
    }
  }
  const bool rgb = values.ndim() == 2 && values.shape(1) == 3;
  if (!(values.ndim() == 1 && values.shape(0) == n) && !(rgb && values.shape(0) == n)) {
    throw Error("brdf has shape " + shape_text(values) + ": expected (" + std::to_string(n) +
                ",) for one channel or (" + std::to_string(n) + ", 3) for RGB");
  }
  std::optional<py::array> sigmas;
  if (!sigma.is_none()) {
    sigmas = as_doubles(sigma, "sigma");
    if (sigmas->ndim() != values.ndim() || sigmas->shape(0) != n ||
        (rgb && sigmas->shape(1) != 3)) {
      throw Error("sigma has shape " + shape_text(*sigmas) + ", brdf " + shape_text(values) +
                  ": they must match");
    }
  }
  if (n == 0) throw Error("the dataset has no samples");
  auto handle = std::make_shared<DatasetHandle>();
  Dataset& d = handle->data;
  d.channels = rgb ? 3 : 1;
  d.has_sigma = sigmas.has_value();
  d.source = source;
  d.reserve(n);
  const auto refuse = [](const char* name, py::ssize_t i, double v, const char* rule) {
    throw Error(std::string(name) + "[" + std::to_string(i) + "] = " + format_sig(v, 10) + ": " +
                rule);
  };
  const std::array<py::detail::unchecked_reference<double, 1>, 4> angle = {
      angles[0].unchecked<double, 1>(), angles[1].unchecked<double, 1>(),
      angles[2].unchecked<double, 1>(), angles[3].unchecked<double, 1>()};
  // brdf and sigma as (n, channels), whatever their strides.
  const auto element = [&](const py::array& a, py::ssize_t i, int ch) {
    const char* base = static_cast<const char*>(a.data());
    return *reinterpret_cast<const double*>(base + i * a.strides(0) +
                                            (a.ndim() == 2 ? ch * a.strides(1) : 0));
  };
  for (py::ssize_t i = 0; i < n; ++i) {
    double a[4];
    for (int k = 0; k < 4; ++k) {
      a[k] = angle[k](i);
      if (!std::isfinite(a[k])) refuse(kNames[k], i, a[k], "angles must be finite");
      if (k % 2 == 0 && !(a[k] >= 0.0 && a[k] <= 90.0)) {
        refuse(kNames[k], i, a[k], "polar angles must be in [0, 90] degrees");
      }
    }
    double f[3], sigma_values[3];
    const double* s = sigmas ? sigma_values : nullptr;
    for (int ch = 0; ch < d.channels; ++ch) {
      f[ch] = element(values, i, ch);
      if (sigmas) sigma_values[ch] = element(*sigmas, i, ch);
    }
    for (int ch = 0; ch < d.channels; ++ch) {
      if (!std::isfinite(f[ch])) refuse("brdf", i, f[ch], "values must be finite");
      if (s && !(std::isfinite(s[ch]) && s[ch] > 0.0)) {
        refuse("sigma", i, s[ch], "sigma must be finite and > 0");
      }
    }
    d.add_sample(a[0], a[1], a[2], a[3], f, s);
  }
  return handle;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

DatasetPtr load(const py::object& path_object, const py::object& format,
                const py::kwargs& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path = fspath(path_object);
  // The options of the command line's readers (io/formats.h), by their Python names.
  ReadOptions read;
  if (!format.is_none())
    read.format = std::string(format_name(format_from_name(py::cast<std::string>(format))));
  for (const auto& item : options) {
    const std::string key = py::cast<std::string>(item.first);
    if (key == "encoding") {
      read.encoding = encoding_from_name(py::cast<std::string>(item.second));
    } else if (key == "angles") {
      read.angles = angle_unit_from_name(py::cast<std::string>(item.second));
    } else if (key == "subsample") {
      read.domain.subsample = py::cast<std::size_t>(item.second);
    } else if (key == "max_theta") {
      read.domain.max_theta_deg = py::cast<double>(item.second);
    } else if (key == "exclude") {
      for (const std::string& r : py::cast<std::vector<std::string>>(item.second)) {
        read.domain.exclude.push_back(region_from_name(r));
      }
    } else {
      throw Error("load: unknown option '" + key +
                  "' (known: encoding, angles, subsample, max_theta, exclude)");
    }
  }
  validate(read.domain);
  require_readable(path, "sample file");
  auto handle = std::make_shared<DatasetHandle>();
  without_gil([&] {
    ReadReport report;
    handle->data = read_dataset(path, read, &report);
    handle->read_warnings = report.warnings;
    handle->read_checks = report.checks;
    return 0;
  });
  handle->load_seconds = seconds_since(t0);
  handle->path = path;
  handle->read = read;
  return handle;
}

// The keyword of each design option (anisofit synth refuses the same ones, by design_uses).
const std::map<std::string, DesignOption>& design_keywords() {
  static const std::map<std::string, DesignOption> keywords = {
      {"theta_step", DesignOption::kThetaStep}, {"phi_step", DesignOption::kPhiStep},
      {"theta_max", DesignOption::kThetaMax},   {"rings", DesignOption::kRings},
      {"scan_step", DesignOption::kScanStep},   {"plane_phi_i", DesignOption::kPlanePhiI},
      {"count", DesignOption::kCount},          {"light_theta", DesignOption::kLightTheta},
  };
  return keywords;
}

DatasetPtr synth(const std::string& model, const py::object& params, const std::string& design,
                 std::uint64_t seed, const py::kwargs& options) {
  const ModelParams p = params_from_mapping(member_from_name(model), params);
  Design d;
  d.kind = design_kind_from_name(design);
  Noise noise;
  std::string outlier_mode = "multiply";
  for (const auto& [key, value] : options) {
    const std::string name = py::cast<std::string>(key);
    const auto option = design_keywords().find(name);
    if (option != design_keywords().end() && !design_uses(d.kind, option->second)) {
      throw Error(name + " does not apply to design '" + design + "'");
    }
    const auto number = [&] { return py::cast<double>(value); };
    const auto count = [&] {
      const long long v = py::cast<long long>(value);
      if (v < 0) throw Error(name + " must be >= 0, got " + std::to_string(v));
      return static_cast<std::size_t>(v);
    };
    if (name == "theta_step")
      d.theta_step = number();
    else if (name == "phi_step")
      d.phi_step = number();
    else if (name == "theta_max")
      d.theta_max = number();
    else if (name == "scan_step")
      d.scan_step = number();
    else if (name == "plane_phi_i")
      d.plane_phi_i = py::cast<std::vector<double>>(value);
    else if (name == "light_theta")
      d.light_theta = py::cast<std::vector<double>>(value);
    else if (name == "count")
      d.count = count();
    else if (name == "rings")
      d.rings = count();
    else if (name == "retro_cone")
      d.retro_cone = number();
    else if (name == "grazing")
      d.grazing = count();
    else if (name == "theta_ceiling")
      d.theta_ceiling = number();
    else if (name == "noise_rel")
      noise.relative = number();
    else if (name == "noise_floor")
      noise.floor = number();
    else if (name == "noise_photon")
      noise.photon_gain = number();
    else if (name == "outliers")
      noise.outlier_fraction = number();
    else if (name == "outlier_mode")
      outlier_mode = py::cast<std::string>(value);
    else if (name == "outlier_factor")
      noise.outlier_factor = number();
    else if (name == "write_sigma")
      noise.record_sigma = py::cast<bool>(value);
    else
      throw Error("synth: unknown option '" + name + "'");
  }
  noise.outlier_mode = outlier_mode_from_name(outlier_mode);
  auto handle = std::make_shared<DatasetHandle>();
  InterruptWatch watch;
  const std::function<bool()> interrupted = watch.hook();
  handle->data = watch.run([&] { return synthesize(p, d, noise, seed, nullptr, interrupted); });
  handle->data.source =
      "synthetic " + model + " samples, design " + design + ", seed " + std::to_string(seed);
  return handle;
}

py::array channel_array(const py::object& self, const std::array<std::vector<double>, 3>& v) {
  const Dataset& d = self.cast<DatasetHandle&>().data;
  const py::ssize_t n = static_cast<py::ssize_t>(d.size());
  if (d.channels == 1) return read_only_view(v[0].data(), {n}, self);
  // Channels are stored one array each: an (n, 3) array is a copy.
  std::vector<double> out(3 * d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (int ch = 0; ch < 3; ++ch) out[3 * i + ch] = v[ch][i];
  }
  return owning_array(std::move(out), {n, 3});
}

}  // namespace

void bind_dataset(py::module_& m) {
  py::class_<DatasetHandle, DatasetPtr> cls(m, "Dataset", R"(Gonioreflectometer samples.

Dataset(theta_i, phi_i, theta_o, phi_o, brdf, sigma=None, *, source="arrays") builds one from
arrays: four one-dimensional angle arrays (degrees; phi = 0 along the scratches; theta in
[0, 90]), brdf of shape (n,) or (n, 3) for RGB (1/sr), and optionally sigma (the standard
deviation of brdf, same shape, > 0). The values are checked as the sample file reader checks
them: ValueError names the array and the index of the first bad value.

load(path) and synth(...) make one from a file or a model. The arrays (theta_i, phi_i, theta_o,
phi_o, cos_theta_i, and brdf and sigma for one channel) are read-only views of the samples,
not copies.)");
  def_pickle(cls);
  cls.def(py::init(&dataset_from_arrays), "theta_i"_a, "phi_i"_a, "theta_o"_a, "phi_o"_a, "brdf"_a,
          "sigma"_a = py::none(), py::kw_only(), "source"_a = "arrays");
  const auto angle = [](std::vector<double> Dataset::*member) {
    return [member](const py::object& self) {
      const Dataset& d = self.cast<DatasetHandle&>().data;
      return read_only_view((d.*member).data(), {static_cast<py::ssize_t>(d.size())}, self);
    };
  };
  cls.def_property_readonly("theta_i", angle(&Dataset::theta_i), "light polar angle, degrees")
      .def_property_readonly("phi_i", angle(&Dataset::phi_i), "light azimuth, degrees")
      .def_property_readonly("theta_o", angle(&Dataset::theta_o), "view polar angle, degrees")
      .def_property_readonly("phi_o", angle(&Dataset::phi_o), "view azimuth, degrees")
      .def_property_readonly("cos_theta_i", angle(&Dataset::lz),
                             "cos theta_i (the light's height; intensity = brdf cos theta_i)")
      .def_property_readonly(
          "brdf",
          [](const py::object& self) {
            return channel_array(self, self.cast<DatasetHandle&>().data.brdf);
          },
          "measured BRDF, 1/sr: shape (n,), or (n, 3) for RGB (a copy then)")
      .def_property_readonly(
          "sigma",
          [](const py::object& self) -> py::object {
            const Dataset& d = self.cast<DatasetHandle&>().data;
            if (!d.has_sigma) return py::none();
            return channel_array(self, d.sigma);
          },
          "standard deviation of brdf (1/sr), same shape, or None when not given")
      .def_property_readonly(
          "channels", [](const DatasetHandle& h) { return h.data.channels; }, "1 or 3")
      .def_property_readonly(
          "source", [](const DatasetHandle& h) { return h.data.source; },
          "the file it was read from, or what made it")
      .def_property_readonly(
          "warnings", [](const DatasetHandle& h) { return h.read_warnings; },
          "what reading the file reported (e.g. ignored columns), one sentence each")
      .def("__len__", [](const DatasetHandle& h) { return h.data.size(); })
      .def("__repr__",
           [](const DatasetHandle& h) {
             return "<anisofit.Dataset " + std::to_string(h.data.size()) + " samples, " +
                    (h.data.channels == 1 ? "1 channel" : "3 channels") +
                    (h.data.has_sigma ? ", sigma" : "") + ", from " + h.data.source + ">";
           })
      .def(
          "subset",
          [](const DatasetHandle& h, const std::vector<std::size_t>& indices) {
            for (std::size_t i : indices) {
              if (i >= h.data.size()) {
                throw Error("subset: index " + std::to_string(i) + " is out of range (" +
                            std::to_string(h.data.size()) + " samples)");
              }
            }
            auto out = std::make_shared<DatasetHandle>();
            out->data = h.data.subset(indices);
            return out;
          },
          "indices"_a, "The samples at the given indices, in that order.")
      .def(
          "to_csv",
          [](const DatasetHandle& h, const py::object& path_object,
             const std::vector<std::string>& comments) {
            const std::string path = fspath(path_object);
            try {
              write_samples_csv(path, h.data, comments);
            } catch (const Error& e) {
              throw FileError{e.what(), 0, path};
            }
          },
          "path"_a, "comments"_a = std::vector<std::string>{},
          R"(Writes the samples as a CSV sample file (docs/sample-format.md), atomically: numbers
in the shortest form that reads back to the same double, so load(path) gives the same bits.
OSError if it cannot be written.)");

  m.def("load", &load, "path"_a, "format"_a = py::none(),
        R"(Reads a sample file as the command line does (fit, compare).

format    None (from the file: its extension, or its content) or "csv", "utia", "alta", "astm", "merl",
          "mit", "rgl".
options   encoding="linear"|"srgb" (UTIA), angles="radians"|"degrees" (ALTA, ASTM),
          subsample=N, max_theta=DEG,
          exclude=["retro", ...]: the fit domain, as the command line's options
          (docs/formats.md).
Raises OSError (FileNotFoundError, ...) when the file cannot be opened and ValueError,
naming FILE:LINE:COLUMN, for content the reader refuses.)");
  m.def("synth", &synth, "model"_a, "params"_a = py::none(), "design"_a = "random", py::kw_only(),
        "seed"_a = 0,
        R"(Synthetic samples of a model under a measurement design and noise, as `anisofit synth`.

model, params   as eval(): a member of the family ("takagi", "ohira", "takagi-iso",
                "lambert") and a dict of its parameters (psi in degrees).
design          "grid", "planes", "utia", "random", "halfdiff" or "lights".
seed            the seed of the design's and the noise's random streams (same seed, same bits).
Options (keywords, as the command's flags with '_' for '-'): count, theta_step, phi_step,
theta_max, scan_step, plane_phi_i (list), light_theta (list), rings, retro_cone, grazing, theta_ceiling,
noise_rel, noise_floor, noise_photon, outliers, outlier_mode, outlier_factor, write_sigma.
A design option the design does not use is refused (ValueError). Runs without the GIL;
Ctrl-C stops it and raises KeyboardInterrupt.)");
}

}  // namespace anisofit::python
