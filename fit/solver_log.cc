#include "fit/solver_log.h"

#include <glog/logging.h>

#include <mutex>

namespace anisofit {

void quiet_solver_log() {
  static std::once_flag once;
  std::call_once(once, [] { FLAGS_minloglevel = google::GLOG_FATAL; });
}

std::string solver_failure_text(const std::string& message) {
  std::string first = message.substr(0, message.find('\n'));
  if (first.rfind("ParameterBlock:", 0) == 0) {
    if (first.find("invalid value") != std::string::npos) {
      return "a start value is not a finite number in the solver's units";
    }
    if (first.find("infeasible value") != std::string::npos) {
      return "a start value is outside its bounds";
    }
    return "the solver refused the start";
  }
  while (!first.empty() && (first.back() == '.' || first.back() == ' ')) first.pop_back();
  return first;
}

}  // namespace anisofit
