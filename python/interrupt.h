// Ctrl-C during a long call into the library (a fit, a comparison).
//
// The call runs without the GIL, so Python cannot run its SIGINT handler meanwhile. The
// library asks `hook()` between stages and at every solver iteration (FitOptions::interrupted);
// on the thread that made the call (signals reach Python's main thread) the hook takes the GIL
// for a moment and lets Python run its signal handlers. What a handler raises (by default
// KeyboardInterrupt) is kept, the library stops (throws Interrupted), and raise_kept() raises
// that exception in Python.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <functional>
#include <optional>
#include <thread>

namespace anisofit::python {

class InterruptWatch {
 public:
  InterruptWatch() : caller_(std::this_thread::get_id()) {}
  InterruptWatch(const InterruptWatch&) = delete;
  InterruptWatch& operator=(const InterruptWatch&) = delete;

  std::function<bool()> hook() {
    return [this] { return check(); };
  }

  // True once a signal handler raised; only the calling thread asks Python.
  bool check() {
    if (stop_) return true;
    if (std::this_thread::get_id() != caller_) return false;
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      kept_.emplace();  // takes the exception the handler raised
      stop_ = true;
    }
    return stop_;
  }

  // Raises the kept exception (call with the GIL held, after the library stopped).
  [[noreturn]] void raise_kept() {
    if (kept_) throw std::move(*kept_);
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw pybind11::error_already_set();
  }

 private:
  std::thread::id caller_;
  std::atomic<bool> stop_{false};
  std::optional<pybind11::error_already_set> kept_;
};

}  // namespace anisofit::python
