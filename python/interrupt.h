// Ctrl-C during a long call into the library (a fit, a comparison, a render, synthetic samples).
//
// The call runs without the GIL, so Python cannot run its SIGINT handler meanwhile. The
// library asks `hook()` between stages, at every solver iteration (FitOptions::interrupted)
// and every few thousand units of work in its loops (RenderOptions::interrupted, synthesize's
// `interrupted`; core/interrupt.h); on the thread that made the call (signals reach Python's
// main thread) the hook takes the GIL for a moment, at most once every kAskInterval, and lets
// Python run its signal handlers. What a handler raises (by default KeyboardInterrupt) is
// kept, the library stops (throws Interrupted), and run() raises that exception in Python, as
// it does when the work ended before it saw the request.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <thread>
#include <utility>

#include "core/interrupt.h"

namespace anisofit::python {

class InterruptWatch {
 public:
  // How often, at most, the hook asks Python: a Ctrl-C is seen this much later at worst, and
  // a Python thread running meanwhile gives up the GIL no more often.
  static constexpr std::chrono::milliseconds kAskInterval{20};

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
    const auto now = std::chrono::steady_clock::now();
    if (asked_ && now - *asked_ < kAskInterval) return false;
    asked_ = now;
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      kept_.emplace();  // takes the exception the handler raised
      stop_ = true;
    }
    return stop_;
  }

  // Runs `work` without the GIL (run() is called with it), the library asking hook(). If a
  // signal handler raised meanwhile, raises what it raised, whether the work stopped for it
  // (Interrupted, or another error on its way out) or ended first.
  template <typename F>
  auto run(F&& work) {
    std::optional<decltype(work())> out;
    try {
      pybind11::gil_scoped_release release;
      out.emplace(work());
    } catch (...) {
      if (!stop_) throw;
    }
    if (stop_) raise_kept();
    return std::move(*out);
  }

  // Raises the kept exception (call with the GIL held, after the library stopped).
  [[noreturn]] void raise_kept() {
    if (kept_) throw std::move(*kept_);
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw pybind11::error_already_set();
  }

 private:
  std::thread::id caller_;
  std::optional<std::chrono::steady_clock::time_point> asked_;  // caller's thread only
  std::atomic<bool> stop_{false};
  std::optional<pybind11::error_already_set> kept_;
};

}  // namespace anisofit::python
