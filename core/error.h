// The one exception type for errors a user can cause (bad file, bad option, impossible
// parameters). Its message is meant to be printed as it is. Programmer errors use assert.
#pragma once

#include <stdexcept>
#include <string>

namespace anisofit {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Memory that was not there, with what it was for ("out of memory: could not allocate 2.4 GB
// for the table of 'x.binary'", core/memory.h): an Error to the command line (exit status
// 1), a MemoryError to Python.
class OutOfMemory : public Error {
 public:
  using Error::Error;
};

}  // namespace anisofit
