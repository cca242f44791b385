// anisofit._anisofit: the extension module under the anisofit package (python/anisofit/).
#include <pybind11/stl.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/format.h"
#include "python/common.h"

namespace anisofit::python {

std::string fspath(const py::object& path) {
  return py::cast<std::string>(py::module_::import("os").attr("fspath")(path));
}

void require_readable(const std::string& path, const std::string& what) {
  errno = 0;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FileError{"cannot read " + what + " '" + path + "': " + std::strerror(EISDIR), EISDIR,
                    path};
  }
  std::ifstream probe(path, std::ios::binary);
  if (!probe) {
    const int e = errno != 0 ? errno : ENOENT;
    throw FileError{"cannot read " + what + " '" + path + "': " + std::strerror(e), e, path};
  }
}

std::vector<double> parameter_values(const std::string& name, const py::handle& value) {
  std::vector<double> values;
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value)) {
    throw Error("parameter '" + name + "': expected a number or three numbers (r, g, b), got " +
                std::string(py::str(py::repr(value))));
  }
  if (py::isinstance<py::sequence>(value) || py::isinstance<py::array>(value)) {
    for (const py::handle item : value) values.push_back(py::cast<double>(item));
  } else {
    values.push_back(py::cast<double>(value));
  }
  return values;
}

std::string assignment_text(const std::string& name, const py::handle& value) {
  const std::vector<double> values = parameter_values(name, value);
  std::string text = name + "=";
  for (std::size_t k = 0; k < values.size(); ++k) {
    text += (k ? "," : "") + format_exact(values[k]);
  }
  return text;
}

ModelParams params_from_mapping(FamilyMember member, const py::handle& params) {
  std::vector<std::string> assignments;
  if (!params.is_none()) {
    if (!py::isinstance<py::dict>(params)) {
      throw Error("params: expected a dict of name -> value (e.g. {'a': 0.05, 'b': 0.2}), got " +
                  std::string(py::str(py::type::of(params).attr("__name__"))));
    }
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(params)) {
      if (!py::isinstance<py::str>(key)) {
        throw Error("params: names must be strings, got " + std::string(py::str(py::repr(key))));
      }
      assignments.push_back(assignment_text(py::cast<std::string>(key), value));
    }
  }
  return member_params_from_assignments(member, assignments);
}

py::array float64_array(const py::handle& value, const std::string& name, const char* what) {
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asarray")(value, py::arg("dtype") = "float64");
  } catch (py::error_already_set& e) {
    if (e.matches(PyExc_MemoryError)) throw;
    throw Error(name + ": expected " + what + ", got " + std::string(py::str(py::repr(value))));
  }
  if (!py::isinstance<py::array>(a)) {
    throw Error(name + ": expected " + what + ", got " + std::string(py::str(py::repr(value))));
  }
  return py::reinterpret_borrow<py::array>(a);
}

void copy_elements(const py::array& a, double* out) {
  // A writable array over `out` (the capsule, which frees nothing, keeps numpy from copying).
  const std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  py::array into(py::dtype::of<double>(), shape, {}, out, py::capsule(out, [](void*) {}));
  py::module_::import("numpy").attr("copyto")(into, a);
}

py::array read_only_view(const double* values, std::vector<py::ssize_t> shape,
                         const py::handle& owner) {
  py::array view(py::dtype::of<double>(), shape, {}, values, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

}  // namespace anisofit::python

PYBIND11_MODULE(_anisofit, m) {
  namespace py = pybind11;
  using namespace anisofit::python;
  m.doc() =
      "anisofit: fit anisotropic reflection models (Takagi's microfacet ellipsoid, Ohira's "
      "intensity ellipsoid) to gonioreflectometer samples. The C++ library of the anisofit "
      "command line, called directly: the same evaluation, fits, reports and renders.";
  m.attr("__version__") = ANISOFIT_VERSION;

  // Errors a user can cause: anisofit::Error is a bad parameter or bad data (ValueError, the
  // message names the parameter, or the file, line and column); FileError an OSError;
  // OutOfMemory (the size and what it was for) a MemoryError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& e) {
      PyObject* args = e.errno_value != 0 ? Py_BuildValue("(iss)", e.errno_value, e.message.c_str(),
                                                          e.filename.c_str())
                                          : Py_BuildValue("(s)", e.message.c_str());
      PyErr_SetObject(PyExc_OSError, args);
      Py_XDECREF(args);
    } catch (const anisofit::OutOfMemory& e) {
      PyErr_SetString(PyExc_MemoryError, e.what());
    } catch (const anisofit::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  bind_eval(m);
  bind_dataset(m);
  bind_fit(m);
  bind_compare(m);
  bind_render(m);
  bind_export(m);
}
