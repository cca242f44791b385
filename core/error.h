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

}  // namespace anisofit
