// anisofit.fit and anisofit.FitResult: fit/solver.h's fit() with the command line's option
// parsers (fit/options.h), and the result as Python values.
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "core/format.h"
#include "core/parse.h"
#include "fit/options.h"
#include "fit/solver.h"
#include "io/fit_json.h"
#include "python/common.h"
#include "python/interrupt.h"

namespace anisofit::python {
namespace {

using namespace pybind11::literals;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One value or an RGB tuple, as the JSON (one number, or [r, g, b]).
py::object values_object(const std::vector<double>& values) {
  if (values.size() == 1) return py::float_(values[0]);
  return py::tuple(py::cast(values));
}

py::dict named_dict(const std::vector<NamedValue>& list) {
  py::dict out;
  for (const NamedValue& nv : list) out[py::str(nv.name)] = values_object(nv.values);
  return out;
}

// The standard error of a free parameter named as in FitResult::free_names ("ks[1]" for the
// green ks of an RGB fit).
double stderr_of(const FitResult& r, const std::string& free_name) {
  std::string name = free_name;
  std::size_t channel = 0;
  if (const auto bracket = free_name.find('['); bracket != std::string::npos) {
    name = free_name.substr(0, bracket);
    channel = std::stoul(free_name.substr(bracket + 1));
  }
  for (const NamedValue& nv : r.stderrs) {
    if (nv.name == name && channel < nv.values.size()) return nv.values[channel];
  }
  return kNaN;
}

py::array_t<double> matrix(const std::vector<std::vector<double>>& rows) {
  const py::ssize_t k = static_cast<py::ssize_t>(rows.size());
  std::vector<double> flat;
  flat.reserve(k * k);
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  return owning_array(std::move(flat), {k, k});
}

// Covariance of the free parameters (FitResult.free order, psi in degrees): the correlation
// scaled by the standard errors, cov_ij = rho_ij se_i se_j. NaN where either is unknown.
py::array_t<double> covariance(const FitResult& r) {
  std::vector<std::vector<double>> cov = r.correlation;
  for (std::size_t i = 0; i < cov.size(); ++i) {
    for (std::size_t j = 0; j < cov.size(); ++j) {
      cov[i][j] *= stderr_of(r, r.free_names[i]) * stderr_of(r, r.free_names[j]);
    }
  }
  return matrix(cov);
}

py::dict by_region(const FitResult& r, double RegionError::*member) {
  py::dict out;
  for (Region region : kRegions) {
    const RegionError& e = r.by_region[static_cast<int>(region)];
    out[py::str(std::string(region_name(region)))] =
        e.count ? py::object(py::float_(e.*member)) : py::object(py::none());
  }
  return out;
}

// A warning as data: its code, its sentence and the values the sentence is made from.
struct FitWarning {
  std::string code;
  std::string message;
  py::dict values;
};

std::vector<FitWarning> warnings_list(const FitResult& r) {
  std::vector<FitWarning> out;
  for (const Warning& w : r.warnings) {
    py::dict values;
    for (const auto& [key, value] : w.values) {
      if (const double* d = std::get_if<double>(&value)) {
        values[py::str(key)] = py::float_(*d);
      } else if (const std::string* t = std::get_if<std::string>(&value)) {
        values[py::str(key)] = py::str(*t);
      } else {
        py::list names;
        for (const std::string& n : std::get<std::vector<std::string>>(value)) names.append(n);
        values[py::str(key)] = names;
      }
    }
    out.push_back({std::string(warning_code_name(w.code)), warning_message(w), values});
  }
  return out;
}

// gauge="c=1", "r=1" or "ks=V": the parameter held and its value.
Gauge gauge_from_text(const std::string& text, FamilyMember model) {
  const auto eq = text.find('=');
  const std::optional<double> value =
      eq == std::string::npos ? std::nullopt : parse_finite(std::string_view(text).substr(eq + 1));
  if (!value) {
    throw Error("gauge '" + text + "': expected " + shape_scale_name(model) +
                "=V or ks=V with V a positive number; " + gauge_reason(model));
  }
  try {
    return gauge_holding(text.substr(0, eq), *value, model);
  } catch (const Error& e) {
    throw Error("gauge '" + text + "': " + e.what());
  }
}

// ceiling: "auto", "none" or a positive number (BRDF, 1/sr), as --ceiling takes it.
Ceiling ceiling_from(const py::object& ceiling) {
  try {
    if (py::isinstance<py::str>(ceiling)) return parse_ceiling(py::cast<std::string>(ceiling));
    if (!py::isinstance<py::bool_>(ceiling) &&
        (py::isinstance<py::float_>(ceiling) || py::isinstance<py::int_>(ceiling))) {
      const double v = py::cast<double>(ceiling);
      if (!(std::isfinite(v) && v > 0.0)) return parse_ceiling(format_sig(v));  // refused
      Ceiling c;
      c.kind = Ceiling::Kind::kGiven;
      c.value = v;
      return c;
    }
    return parse_ceiling(py::cast<std::string>(py::str(ceiling)));  // refused, as text
  } catch (const Error& e) {
    throw Error(std::string("ceiling: ") + e.what());
  }
}

FitOptions fit_options(const std::string& model, const py::object& free, const py::object& gauge,
                       const std::string& residual, const py::object& loss,
                       const py::object& ceiling, const py::object& init, int threads, int starts,
                       bool outside_paper_domain) {
  FitOptions options;
  options.model = member_from_name(model);
  std::vector<std::string> free_names;
  if (free.is_none()) {
    // psi free wherever the model has a scratch direction.
    if (options.model == FamilyMember::kTakagi || options.model == FamilyMember::kOhira) {
      free_names.push_back("psi");
    }
  } else if (py::isinstance<py::str>(free)) {
    free_names.push_back(py::cast<std::string>(free));
  } else {
    free_names = py::cast<std::vector<std::string>>(free);
  }
  for (const std::string& f : free_names) {
    try {
      free_parameter(f, options.model, &options);
    } catch (const Error& e) {
      throw Error("free '" + f + "': " + e.what());
    }
  }
  if (!gauge.is_none())
    options.gauge = gauge_from_text(py::cast<std::string>(gauge), options.model);
  options.residual = parse_residual_space(residual);
  options.loss = parse_loss(loss.is_none() ? "none" : py::cast<std::string>(loss));
  options.ceiling = ceiling_from(ceiling);
  if (!init.is_none()) {
    if (!py::isinstance<py::dict>(init)) {
      throw Error("init: expected a dict of name -> value (e.g. {'a': 0.1, 'psi': 30})");
    }
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(init)) {
      const std::string name = py::cast<std::string>(key);
      try {
        set_initial_value(name, parameter_values(name, value), options.model, &options);
      } catch (const Error& e) {
        throw Error("init " + name + ": " + e.what());
      }
    }
  }
  if (threads < 0) throw Error("threads must be >= 0 (0: all), got " + std::to_string(threads));
  if (starts < 1) throw Error("starts must be >= 1, got " + std::to_string(starts));
  options.threads = threads;
  options.starts = starts;
  options.paper_domain = !outside_paper_domain;
  return options;
}

FitHandle run_fit(const DatasetHandle& dataset, const std::string& model, const py::object& free,
                  const py::object& gauge, const std::string& residual, const py::object& loss,
                  const py::object& ceiling, const py::object& init, int threads, int starts,
                  bool outside_paper_domain) {
  const FitOptions options = fit_options(model, free, gauge, residual, loss, ceiling, init, threads,
                                         starts, outside_paper_domain);
  FitOptions watched = options;
  InterruptWatch watch;
  watched.interrupted = watch.hook();
  FitHandle out;
  out.data = dataset.data.source;
  out.load_seconds = dataset.load_seconds;
  out.result = watch.run([&] { return fit(dataset.data, watched); });
  return out;
}

using FitClass = py::class_<FitHandle>;

// FitResult's model and parameters: values, standard errors, covariance and correlation of
// the free ones, gauge invariants.
void def_parameters(FitClass& cls) {
  const auto r = [](const FitHandle& h) -> const FitResult& { return h.result; };
  cls.def_property_readonly(
         "model", [r](const FitHandle& h) { return std::string(member_name(r(h).model)); },
         "the family member fitted: lambert, takagi-iso, takagi or ohira")
      .def_property_readonly(
          "lobe", [r](const FitHandle& h) { return std::string(lobe_name(r(h).params.lobe)); },
          "the model eval() takes for this fit: takagi or ohira")
      .def_property_readonly(
          "params", [r](const FitHandle& h) { return named_dict(r(h).values); },
          "every parameter: name -> value (psi in degrees), a tuple (r, g, b) for per-channel "
          "ones of an RGB fit; NaN where not identifiable. Usable as eval()'s params.")
      .def_property_readonly(
          "stderr", [r](const FitHandle& h) { return named_dict(r(h).stderrs); },
          "standard errors of the free parameters, same form (0 for a held channel, NaN when "
          "unknown)")
      .def_property_readonly(
          "free", [r](const FitHandle& h) { return r(h).free_names; },
          "the free parameters, rows and columns of covariance and correlation")
      .def_property_readonly(
          "covariance", [r](const FitHandle& h) { return covariance(r(h)); },
          "covariance of the free parameters (order of .free, psi in degrees)")
      .def_property_readonly(
          "correlation", [r](const FitHandle& h) { return matrix(r(h).correlation); },
          "correlation of the free parameters (order of .free)")
      .def_property_readonly(
          "covariance_kind", [r](const FitHandle& h) { return r(h).covariance_kind; },
          "what the standard errors assume, in words")
      .def_property_readonly(
          "invariants", [r](const FitHandle& h) { return named_dict(r(h).invariants); },
          "the quantities the data determine whatever the gauge: a/c, b/c, ks*c (p/r, q/r, ks*r)")
      .def_property_readonly(
          "invariants_stderr",
          [r](const FitHandle& h) { return named_dict(r(h).invariant_stderrs); },
          "their standard errors");
}

// FitResult's errors of the model over the samples, and the criteria that rank fits.
void def_errors(FitClass& cls) {
  const auto r = [](const FitHandle& h) -> const FitResult& { return h.result; };
  cls.def_property_readonly(
         "rmse", [r](const FitHandle& h) { return r(h).rmse; },
         "root mean square intensity error, unweighted")
      .def_property_readonly(
          "rmse_by_region", [r](const FitHandle& h) { return by_region(r(h), &RegionError::rmse); },
          "region -> rmse (None for a region without samples): grazing_same_side, specular, "
          "retro, other")
      .def_property_readonly(
          "relative_error_by_region",
          [r](const FitHandle& h) { return by_region(r(h), &RegionError::relative_error); },
          "region -> |I_model - I_data| / |I_data| (None without samples)")
      .def_property_readonly(
          "n_by_region",
          [r](const FitHandle& h) {
            py::dict out;
            for (Region region : kRegions) {
              out[py::str(std::string(region_name(region)))] =
                  r(h).by_region[static_cast<int>(region)].count;
            }
            return out;
          },
          "region -> number of samples")
      .def_property_readonly(
          "aic", [r](const FitHandle& h) { return r(h).aic; }, "Akaike information criterion")
      .def_property_readonly(
          "bic", [r](const FitHandle& h) { return r(h).bic; }, "Bayesian information criterion")
      .def_property_readonly(
          "cost", [r](const FitHandle& h) { return r(h).cost; },
          "1/2 sum of squared (weighted, robustified) residuals")
      .def_property_readonly(
          "n_samples", [r](const FitHandle& h) { return r(h).n_samples; }, "rows of the dataset")
      .def_property_readonly(
          "n_free", [r](const FitHandle& h) { return r(h).n_free; }, "free parameters");
}

// FitResult's account of the solver: how it stopped, what the solution rests on, the
// warnings.
void def_solver(FitClass& cls) {
  const auto r = [](const FitHandle& h) -> const FitResult& { return h.result; };
  cls.def_property_readonly(
         "converged", [r](const FitHandle& h) { return r(h).converged; }, "Ceres converged")
      .def_property_readonly(
          "termination", [r](const FitHandle& h) { return r(h).termination; }, "why Ceres stopped")
      .def_property_readonly(
          "iterations", [r](const FitHandle& h) { return r(h).iterations; },
          "Ceres iterations of the polish that won")
      .def_property_readonly(
          "seconds", [r](const FitHandle& h) { return r(h).seconds; }, "wall time of the fit")
      .def_property_readonly(
          "gauge", [r](const FitHandle& h) { return r(h).gauge; }, "the parameter held, e.g. c=1")
      .def_property_readonly(
          "rank_deficient", [r](const FitHandle& h) { return r(h).rank_deficient; },
          "the data cannot determine some parameters separately (see warnings)")
      .def_property_readonly(
          "active_bounds", [r](const FitHandle& h) { return r(h).active_bounds; },
          "bounds the solution rests on")
      .def_property_readonly(
          "at_bound",
          [r](const FitHandle& h) {
            py::dict d;
            for (const BoundAt& b : r(h).at_bound) d[py::str(b.parameter)] = b.side;
            return d;
          },
          "solver variables at a bound of their domain: name -> 'lower' or 'upper' (no "
          "symmetric standard error; the others' are conditional on them)")
      .def_property_readonly(
          "first_order_ok", [r](const FitHandle& h) { return r(h).first_order_ok; },
          "the first-order (KKT) conditions hold at the solution (docs/fitting.md Optimality)")
      .def_property_readonly(
          "warnings", [r](const FitHandle& h) { return warnings_list(r(h)); },
          "what the result does not support, as Warning objects (code, message, values)");
}

// FitResult's methods: the JSON file and the summary the command line writes, eval(), repr.
void def_methods(FitClass& cls) {
  const auto r = [](const FitHandle& h) -> const FitResult& { return h.result; };
  cls.def(
         "to_json",
         [r](const FitHandle& h) {
           return fit_file_json(r(h), h.data, h.load_seconds).dump(2) + "\n";
         },
         "The JSON text `anisofit fit DATA --json FILE` writes (data: Dataset.source).")
      .def(
          "summary", [r](const FitHandle& h) { return fit_result_summary(r(h)); },
          "The readable summary `anisofit fit` prints.")
      .def(
          "eval",
          [r](const FitHandle& h, const py::object& theta_i, const py::object& phi_i,
              const py::object& theta_o, const py::object& phi_o, bool degrees, bool jacobian) {
            return eval_model(r(h).params, theta_i, phi_i, theta_o, phi_o, degrees, jacobian);
          },
          "theta_i"_a, "phi_i"_a, "theta_o"_a, "phi_o"_a, py::kw_only(), "degrees"_a = true,
          "jacobian"_a = false,
          "anisofit.eval() of the fitted model: (brdf, intensity[, jacobian]).")
      .def("__repr__", [r](const FitHandle& h) {
        return "<anisofit.FitResult " + std::string(member_name(r(h).model)) + ", " +
               std::to_string(r(h).n_samples) + " samples, rmse " + std::to_string(r(h).rmse) +
               ", " + std::to_string(r(h).warnings.size()) + " warnings>";
      });
}

}  // namespace

void bind_fit(py::module_& m) {
  py::class_<FitWarning>(m, "FitWarning", R"(A warning of a fit: what the data do not support.

code      a stable snake_case name to act on in a script
message   the sentence the command line prints
values    the numbers and names the sentence is made from (dict))")
      .def_readonly("code", &FitWarning::code)
      .def_readonly("message", &FitWarning::message)
      .def_readonly("values", &FitWarning::values)
      .def("__str__", [](const FitWarning& w) { return w.message; })
      .def(py::pickle(
          [](const FitWarning& w) { return py::make_tuple(w.code, w.message, w.values); },
          [](const py::tuple& t) {
            if (t.size() != 3) throw Error("not the pickled state of an anisofit.FitWarning");
            return FitWarning{t[0].cast<std::string>(), t[1].cast<std::string>(),
                              t[2].cast<py::dict>()};
          }))
      .def("__repr__", [](const FitWarning& w) {
        return "<anisofit.FitWarning " + w.code + ": " + w.message + ">";
      });
  FitClass cls(m, "FitResult", R"(The outcome of fit(): parameters, their standard
errors and covariance, gauge-invariant quantities, errors by angular region, AIC and BIC, and
warnings. to_json() is the file `anisofit fit --json` writes for the same samples.)");
  def_parameters(cls);
  def_errors(cls);
  def_solver(cls);
  def_methods(cls);
  def_pickle(cls);

  m.def("fit", &run_fit, "dataset"_a, "model"_a = "takagi", py::kw_only(), "free"_a = py::none(),
        "gauge"_a = py::none(), "residual"_a = "linear", "loss"_a = py::none(),
        "ceiling"_a = "auto", "init"_a = py::none(), "threads"_a = 0, "starts"_a = 4,
        "outside_paper_domain"_a = false,
        R"(Fits a member of the model family to a Dataset, as `anisofit fit` does (no initial guess
needed). Returns a FitResult.

model     "takagi", "ohira", "takagi-iso" or "lambert".
free      parameters freed beyond the always-free ones: "psi" (the scratch angle), "ka"
          (ambient) and/or "light-scale" (one scale per fixed light, the brightest held at 1:
          to_json()["light_scales"]; docs/fitting.md). None: ("psi",) for takagi and ohira, () for the isotropic members;
          () holds psi at 0 (or at init's psi), as the command line does without --free.
gauge     the parameter held: "c=1" (takagi; "r=1" for ohira; the default) or "ks=V".
residual  "linear" or "log".
loss      None, "huber:S" or "cauchy:S" (S in residual units), "huber:auto" or
          "cauchy:auto" (S from the data, docs/fitting.md).
ceiling   "auto" (the default: a pile-up of samples at the data's largest value is fitted as
          censored, with a `saturated` warning), "none" (every value fitted as measured) or
          a number V (BRDF, 1/sr): the samples at or above V are censored, the model only
          asked to reach V there (docs/fitting.md "Saturated samples").
init      dict name -> value to start from instead of the grid search (psi in degrees);
          only the model's own parameters (lambert: kd ka; takagi-iso: a c ks kd ka), as
          the command line's --init: another name raises ValueError.
threads   0: all hardware threads.  starts: grid starts polished by Ceres.
outside_paper_domain  drop the paper's domain bounds (a <= b <= c; p, q < r).

The fit runs without the GIL (other Python threads run meanwhile); Ctrl-C stops it within
a solver iteration and raises KeyboardInterrupt. ValueError for an unknown
model or parameter, an option that does not belong to the model, or an empty dataset.)");
}

}  // namespace anisofit::python
