// Pickling: the state of each class a user holds (Dataset, FitResult, FitWarning, Candidate,
// Comparison) as plain Python values, every field of the C++ object, so that
// pickle.loads(pickle.dumps(x)) is equal to x in every attribute and every output (to_json(),
// summary(), eval()). A state carries its version first; another version is refused.
#include <pybind11/stl.h>

#include <cstring>

#include "python/common.h"

namespace anisofit::python {
namespace {

using namespace pybind11::literals;

constexpr int kStateVersion = 1;

[[noreturn]] void bad_state(const char* cls) {
  throw Error(std::string("not the pickled state of an anisofit.") + cls +
              " of this version of anisofit");
}

py::dict versioned(const char* cls, const py::tuple& state) {
  if (state.size() != 2 || !py::isinstance<py::int_>(state[0]) ||
      state[0].cast<int>() != kStateVersion || !py::isinstance<py::dict>(state[1])) {
    bad_state(cls);
  }
  return state[1].cast<py::dict>();
}

template <typename T>
T field(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw Error(std::string("pickled state: no field '") + key + "'");
  return d[key].cast<T>();
}

// ModelParams, every field (the channels beyond `channels` included: they are read by nothing,
// but equality is of the whole object).
py::dict params_state(const ModelParams& p) {
  return py::dict("lobe"_a = static_cast<int>(p.lobe), "channels"_a = p.channels, "s1"_a = p.s1,
                  "s2"_a = p.s2, "s3"_a = p.s3, "psi"_a = p.psi, "ks"_a = p.ks, "kd"_a = p.kd,
                  "ka"_a = p.ka);
}

ModelParams params_from_state(const py::dict& d) {
  ModelParams p;
  p.lobe = static_cast<Lobe>(field<int>(d, "lobe"));
  p.channels = field<int>(d, "channels");
  p.s1 = field<double>(d, "s1");
  p.s2 = field<double>(d, "s2");
  p.s3 = field<double>(d, "s3");
  p.psi = field<double>(d, "psi");
  p.ks = field<std::array<double, kMaxChannels>>(d, "ks");
  p.kd = field<std::array<double, kMaxChannels>>(d, "kd");
  p.ka = field<std::array<double, kMaxChannels>>(d, "ka");
  return p;
}

using NamedState = std::vector<std::pair<std::string, std::vector<double>>>;

NamedState named_state(const std::vector<NamedValue>& list) {
  NamedState out;
  for (const NamedValue& nv : list) out.emplace_back(nv.name, nv.values);
  return out;
}

std::vector<NamedValue> named_from_state(const py::dict& d, const char* key) {
  std::vector<NamedValue> out;
  for (auto& [name, values] : field<NamedState>(d, key)) out.push_back({name, values});
  return out;
}

// A warning's values keep their kinds: a number, a text or a list of names.
py::list warning_values_state(const Warning& w) {
  py::list out;
  for (const auto& [key, value] : w.values) {
    if (const double* d = std::get_if<double>(&value)) {
      out.append(py::make_tuple(key, "number", *d));
    } else if (const std::string* t = std::get_if<std::string>(&value)) {
      out.append(py::make_tuple(key, "text", *t));
    } else {
      out.append(py::make_tuple(key, "names", std::get<std::vector<std::string>>(value)));
    }
  }
  return out;
}

Warning warning_from_state(const py::tuple& t) {
  const std::string code = t[0].cast<std::string>();
  Warning w;
  bool known = false;
  for (WarningCode c : kWarningCodes) {
    if (warning_code_name(c) == code) w.code = c, known = true;
  }
  if (!known) throw Error("pickled state: unknown warning code '" + code + "'");
  for (const py::handle item : t[1]) {
    const auto v = item.cast<py::tuple>();
    const std::string key = v[0].cast<std::string>(), kind = v[1].cast<std::string>();
    if (kind == "number") {
      w.values.emplace_back(key, v[2].cast<double>());
    } else if (kind == "text") {
      w.values.emplace_back(key, v[2].cast<std::string>());
    } else {
      w.values.emplace_back(key, v[2].cast<std::vector<std::string>>());
    }
  }
  return w;
}

py::dict result_state(const FitResult& r) {
  py::dict d("model"_a = std::string(member_name(r.model)), "gauge"_a = r.gauge,
             "residual"_a = r.residual, "loss"_a = r.loss, "params"_a = params_state(r.params),
             "values"_a = named_state(r.values), "stderrs"_a = named_state(r.stderrs),
             "invariants"_a = named_state(r.invariants),
             "invariant_stderrs"_a = named_state(r.invariant_stderrs),
             "free_names"_a = r.free_names, "correlation"_a = r.correlation,
             "covariance_kind"_a = r.covariance_kind, "rank_deficient"_a = r.rank_deficient,
             "rmse"_a = r.rmse, "cost"_a = r.cost, "aic"_a = r.aic, "bic"_a = r.bic);
  py::list regions;
  for (const RegionError& e : r.by_region) {
    regions.append(py::make_tuple(e.count, e.rmse, e.relative_error, e.floored));
  }
  d["by_region"] = regions;
  d["counts"] = py::make_tuple(r.n_samples, r.n_residuals, r.n_free, r.iterations, r.starts_tried);
  d["seconds"] = r.seconds;
  d["stage_seconds"] = r.stage_seconds;
  d["converged"] = r.converged;
  d["termination"] = r.termination;
  d["active_bounds"] = r.active_bounds;
  py::list bounds;
  for (const BoundAt& b : r.at_bound) bounds.append(py::make_tuple(b.parameter, b.side, b.bound));
  d["at_bound"] = bounds;
  d["first_order"] = py::make_tuple(r.first_order_decrement, r.first_order_ok);
  d["tails"] = py::make_tuple(r.noise_level, r.tail_share);
  py::list warnings;
  for (const Warning& w : r.warnings) {
    warnings.append(
        py::make_tuple(std::string(warning_code_name(w.code)), warning_values_state(w)));
  }
  d["warnings"] = warnings;
  return d;
}

FitResult result_from_state(const py::dict& d) {
  FitResult r;
  r.model = member_from_name(field<std::string>(d, "model"));
  r.gauge = field<std::string>(d, "gauge");
  r.residual = field<std::string>(d, "residual");
  r.loss = field<std::string>(d, "loss");
  r.params = params_from_state(field<py::dict>(d, "params"));
  r.values = named_from_state(d, "values");
  r.stderrs = named_from_state(d, "stderrs");
  r.invariants = named_from_state(d, "invariants");
  r.invariant_stderrs = named_from_state(d, "invariant_stderrs");
  r.free_names = field<std::vector<std::string>>(d, "free_names");
  r.correlation = field<std::vector<std::vector<double>>>(d, "correlation");
  r.covariance_kind = field<std::string>(d, "covariance_kind");
  r.rank_deficient = field<bool>(d, "rank_deficient");
  r.rmse = field<double>(d, "rmse");
  r.cost = field<double>(d, "cost");
  r.aic = field<double>(d, "aic");
  r.bic = field<double>(d, "bic");
  const auto regions = field<py::list>(d, "by_region");
  if (regions.size() != r.by_region.size()) bad_state("FitResult");
  for (std::size_t k = 0; k < r.by_region.size(); ++k) {
    const auto t = regions[k].cast<py::tuple>();
    r.by_region[k] = {t[0].cast<std::size_t>(), t[1].cast<double>(), t[2].cast<double>(),
                      t[3].cast<bool>()};
  }
  const auto counts = field<py::tuple>(d, "counts");
  r.n_samples = counts[0].cast<std::size_t>();
  r.n_residuals = counts[1].cast<std::size_t>();
  r.n_free = counts[2].cast<int>();
  r.iterations = counts[3].cast<int>();
  r.starts_tried = counts[4].cast<int>();
  r.seconds = field<double>(d, "seconds");
  r.stage_seconds = field<std::vector<std::pair<std::string, double>>>(d, "stage_seconds");
  r.converged = field<bool>(d, "converged");
  r.termination = field<std::string>(d, "termination");
  r.active_bounds = field<std::vector<std::string>>(d, "active_bounds");
  for (const py::handle item : field<py::list>(d, "at_bound")) {
    const auto t = item.cast<py::tuple>();
    r.at_bound.push_back({t[0].cast<std::string>(), t[1].cast<std::string>(), t[2].cast<double>()});
  }
  const auto first_order = field<py::tuple>(d, "first_order");
  r.first_order_decrement = first_order[0].cast<double>();
  r.first_order_ok = first_order[1].cast<bool>();
  const auto tails = field<py::tuple>(d, "tails");
  r.noise_level = tails[0].cast<double>();
  r.tail_share = tails[1].cast<double>();
  for (const py::handle item : field<py::list>(d, "warnings")) {
    r.warnings.push_back(warning_from_state(item.cast<py::tuple>()));
  }
  return r;
}

py::tuple fit_state(const FitHandle& h) {
  return py::make_tuple(kStateVersion,
                        py::dict("result"_a = result_state(h.result), "data"_a = h.data,
                                 "load_seconds"_a = h.load_seconds));
}

FitHandle fit_from_state(const py::tuple& state) {
  const py::dict d = versioned("FitResult", state);
  return {result_from_state(field<py::dict>(d, "result")), field<std::string>(d, "data"),
          field<double>(d, "load_seconds")};
}

// A Dataset's arrays, every one (the directions and half vectors too, as the reader computed
// them), as float64 bytes.
using DatasetArray = std::vector<double> Dataset::*;
constexpr std::pair<const char*, DatasetArray> kDatasetArrays[] = {{"theta_i", &Dataset::theta_i},
                                                                   {"phi_i", &Dataset::phi_i},
                                                                   {"theta_o", &Dataset::theta_o},
                                                                   {"phi_o", &Dataset::phi_o},
                                                                   {"lx", &Dataset::lx},
                                                                   {"ly", &Dataset::ly},
                                                                   {"lz", &Dataset::lz},
                                                                   {"vx", &Dataset::vx},
                                                                   {"vy", &Dataset::vy},
                                                                   {"vz", &Dataset::vz},
                                                                   {"hx", &Dataset::hx},
                                                                   {"hy", &Dataset::hy},
                                                                   {"hz", &Dataset::hz}};

py::bytes array_bytes(const std::vector<double>& v) {
  return py::bytes(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

std::vector<double> array_from_bytes(const py::handle& b, std::size_t n) {
  const std::string raw = b.cast<std::string>();
  if (raw.size() != n * sizeof(double)) bad_state("Dataset");
  std::vector<double> v(n);
  std::memcpy(v.data(), raw.data(), raw.size());
  return v;
}

py::tuple dataset_state(const DatasetHandle& h) {
  const Dataset& d = h.data;
  py::dict arrays;
  for (const auto& [name, member] : kDatasetArrays) arrays[name] = array_bytes(d.*member);
  py::list brdf, sigma;
  for (int c = 0; c < kMaxChannels; ++c) {
    brdf.append(array_bytes(d.brdf[c]));
    sigma.append(array_bytes(d.sigma[c]));
  }
  return py::make_tuple(
      kStateVersion,
      py::dict("n"_a = d.size(), "channels"_a = d.channels, "has_sigma"_a = d.has_sigma,
               "sigma_estimated"_a = d.sigma_estimated, "source"_a = d.source,
               "isotropic"_a = d.isotropic, "arrays"_a = arrays, "brdf"_a = brdf, "sigma"_a = sigma,
               "read_warnings"_a = h.read_warnings, "load_seconds"_a = h.load_seconds));
}

DatasetPtr dataset_from_state(const py::tuple& state) {
  const py::dict s = versioned("Dataset", state);
  auto h = std::make_shared<DatasetHandle>();
  Dataset& d = h->data;
  const auto n = field<std::size_t>(s, "n");
  d.channels = field<int>(s, "channels");
  d.has_sigma = field<bool>(s, "has_sigma");
  d.sigma_estimated = field<bool>(s, "sigma_estimated");
  d.source = field<std::string>(s, "source");
  d.isotropic = field<bool>(s, "isotropic");
  const auto arrays = field<py::dict>(s, "arrays");
  for (const auto& [name, member] : kDatasetArrays) {
    if (!arrays.contains(name)) bad_state("Dataset");
    d.*member = array_from_bytes(arrays[name], n);
  }
  const auto brdf = field<py::list>(s, "brdf"), sigma = field<py::list>(s, "sigma");
  if (brdf.size() != kMaxChannels || sigma.size() != kMaxChannels) bad_state("Dataset");
  for (int c = 0; c < kMaxChannels; ++c) {
    const std::size_t nb = c < d.channels ? n : 0;
    const std::size_t ns = c < d.channels && d.has_sigma ? n : 0;
    d.brdf[c] = array_from_bytes(brdf[c], nb);
    d.sigma[c] = array_from_bytes(sigma[c], ns);
  }
  if (!d.coherent()) bad_state("Dataset");
  h->read_warnings = field<std::vector<std::string>>(s, "read_warnings");
  h->load_seconds = field<double>(s, "load_seconds");
  return h;
}

py::tuple candidate_state(const CandidateView& k) {
  return py::make_tuple(
      kStateVersion,
      py::dict("label"_a = k.label, "fit"_a = fit_state(k.fit), "heldout_rmse"_a = k.heldout_rmse,
               "heldout_stderr"_a = k.heldout_stderr, "delta_bic"_a = k.delta_bic));
}

CandidateView candidate_from_state(const py::tuple& state) {
  const py::dict d = versioned("Candidate", state);
  return {field<std::string>(d, "label"), fit_from_state(field<py::tuple>(d, "fit")),
          field<double>(d, "heldout_rmse"), field<double>(d, "heldout_stderr"),
          field<double>(d, "delta_bic")};
}

py::tuple comparison_state(const Comparison& c) {
  py::list candidates;
  for (const CandidateView& k : c.candidates) candidates.append(candidate_state(k));
  return py::make_tuple(
      kStateVersion,
      py::dict("candidates"_a = candidates, "selected"_a = c.selected, "model"_a = c.model,
               "reason"_a = c.reason, "noise_model"_a = c.noise_model, "notes"_a = c.notes,
               "noise_floor"_a = c.noise_floor, "noise_relative"_a = c.noise_relative,
               "seconds"_a = c.seconds, "summary"_a = c.summary, "report_dir"_a = c.report_dir,
               "report_html"_a = c.report_html, "report_files"_a = c.report_files));
}

Comparison comparison_from_state(const py::tuple& state) {
  const py::dict d = versioned("Comparison", state);
  Comparison c;
  for (const py::handle k : field<py::list>(d, "candidates")) {
    c.candidates.push_back(candidate_from_state(k.cast<py::tuple>()));
  }
  c.selected = field<int>(d, "selected");
  c.model = field<std::optional<std::string>>(d, "model");
  c.reason = field<std::string>(d, "reason");
  c.noise_model = field<std::string>(d, "noise_model");
  c.notes = field<std::vector<std::string>>(d, "notes");
  c.noise_floor = field<double>(d, "noise_floor");
  c.noise_relative = field<double>(d, "noise_relative");
  c.seconds = field<double>(d, "seconds");
  c.summary = field<std::vector<std::string>>(d, "summary");
  c.report_dir = field<std::optional<std::string>>(d, "report_dir");
  c.report_html = field<std::optional<std::string>>(d, "report_html");
  c.report_files = field<std::vector<std::string>>(d, "report_files");
  return c;
}

}  // namespace

void def_pickle(py::class_<DatasetHandle, DatasetPtr>& cls) {
  cls.def(py::pickle(&dataset_state, &dataset_from_state));
}
void def_pickle(py::class_<FitHandle>& cls) { cls.def(py::pickle(&fit_state, &fit_from_state)); }
void def_pickle(py::class_<CandidateView>& cls) {
  cls.def(py::pickle(&candidate_state, &candidate_from_state));
}
void def_pickle(py::class_<Comparison>& cls) {
  cls.def(py::pickle(&comparison_state, &comparison_from_state));
}

}  // namespace anisofit::python
