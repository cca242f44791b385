// A caller's request to stop a long computation (Ctrl-C in the Python module).
//
// Long work (a fit, a comparison, a render, synthetic samples) takes a function it asks now
// and then, `interrupted`; when it answers true the work stops by throwing Interrupted. An
// empty function is never asked. The question may cost something (the Python module takes
// the interpreter's lock to run its signal handlers, python/interrupt.h), so work asks it
// between stages or, inside a loop, through InterruptPoll, every so many units of work.
#pragma once

#include <cstdint>
#include <functional>

#include "core/error.h"

namespace anisofit {

// Thrown by work whose `interrupted` asked it to stop.
class Interrupted : public Error {
 public:
  Interrupted() : Error("interrupted") {}
};

// Throws Interrupted if the caller asks to stop.
inline void stop_if_asked(const std::function<bool()>& interrupted) {
  if (interrupted && interrupted()) throw Interrupted();
}

// Asks `interrupted` once every `stride` units of work done (a unit being whatever the loop
// counts: ray samples, samples), so that a loop asks at a steady rate whatever its size.
// `interrupted` must outlive the poll.
class InterruptPoll {
 public:
  InterruptPoll(const std::function<bool()>& interrupted, std::uint64_t stride)
      : interrupted_(interrupted), stride_(stride) {}

  // Counts `units` more done; asks when a stride is complete (throws Interrupted).
  void done(std::uint64_t units = 1) {
    if (!interrupted_) return;
    count_ += units;
    if (count_ < stride_) return;
    count_ = 0;
    stop_if_asked(interrupted_);
  }

 private:
  const std::function<bool()>& interrupted_;
  std::uint64_t stride_;
  std::uint64_t count_ = 0;
};

}  // namespace anisofit
