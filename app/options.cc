#include "app/options.h"

#include <optional>
#include <string_view>

#include "core/error.h"
#include "core/parse.h"
#include "io/atomic_file.h"

namespace anisofit::app {

const CLI::Validator kWholeNumber(
    [](std::string& text) -> std::string {
      if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
        return "expected a non-negative whole number, got '" + text + "'";
      }
      return "";
    },
    "", "whole number");

const CLI::Validator kPositiveWholeNumber(
    [](std::string& text) -> std::string {
      const bool digits =
          !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || text.find_first_not_of('0') == std::string::npos) {
        return "expected a whole number of at least 1, got '" + text + "'";
      }
      return "";
    },
    "", "whole number >= 1");

const CLI::Validator kFiniteNumber(
    [](std::string& text) -> std::string {
      return parse_finite(text) ? "" : "expected a finite number, got '" + text + "'";
    },
    "", "number");

CLI::Option* add_threads_option(CLI::App* cmd, int* threads) {
  return cmd->add_option("--threads", *threads, "threads (0: all)")
      ->check(kWholeNumber)
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
}

CLI::Option* add_folds_option(CLI::App* cmd, int* folds) {
  const CLI::Validator zero_or_two(
      [](std::string& text) -> std::string {
        return text == "1" ? "1 fold holds nothing out: give 0 (no held-out error) or at least 2"
                           : "";
      },
      "", "0 or >= 2");
  return cmd->add_option("--folds", *folds, "folds of the held-out error (0: none, else >= 2)")
      ->check(kWholeNumber)
      ->check(CLI::Range(0, 1000000))
      ->check(zero_or_two)
      ->capture_default_str();
}

CLI::Option* add_quiet_flag(CLI::App* cmd, bool* quiet) {
  return cmd->add_flag("--quiet,-q", *quiet,
                       "no progress or notes on stderr (stage and candidate lines, a status "
                       "line, 'wrote FILE'); warnings, errors and the results on stdout stay");
}

CLI::Option* add_seed_option(CLI::App* cmd, std::uint64_t* seed, const std::string& what) {
  return cmd->add_option("--seed", *seed, what)->check(kWholeNumber)->capture_default_str();
}

ResidualSpace parse_residual_option(const std::string& text) {
  try {
    return parse_residual_space(text);
  } catch (const Error& e) {
    throw Error(std::string("--residual: ") + e.what());
  }
}

Ceiling parse_ceiling_option(const std::string& text) {
  try {
    return parse_ceiling(text);
  } catch (const Error& e) {
    throw Error(std::string("--ceiling: ") + e.what());
  }
}

LossSpec parse_loss_option(const std::string& text) {
  try {
    return parse_loss(text);
  } catch (const Error& e) {
    throw Error(std::string("--loss: ") + e.what());
  }
}

Gauge parse_gauge_option(const std::string& text, FamilyMember model) {
  const std::string scale = shape_scale_name(model);
  const std::string examples = "--gauge " + scale + "=1 or --gauge ks=1";
  if (text == "none" || text == "all" || text == "free") {
    throw Error("--gauge " + text + " refused: " + gauge_reason(model) + " (e.g. " + examples +
                ")");
  }
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    throw Error("--gauge: expected " + scale + "=V or ks=V, got '" + text + "'");
  }
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  const std::optional<double> v = parse_finite(value);
  if (!v) throw Error("--gauge " + name + ": '" + value + "' is not a positive number");
  try {
    return gauge_holding(name, *v, model);
  } catch (const Error& e) {
    throw Error("--gauge " + text + ": " + e.what());
  }
}

void apply_free_option(const std::string& name, FamilyMember model, FitOptions* options) {
  const std::string scale = shape_scale_name(model);
  try {
    free_parameter(name, model, options);
  } catch (const Error& e) {
    if (name == scale || name == "all") {
      throw Error("--free " + name + " refused: " + e.what() + " Set it with --gauge " + scale +
                  "=V or --gauge ks=V.");
    }
    throw Error("--free " + name + ": " + e.what());
  }
}

void apply_init_option(const std::string& assignment, FamilyMember model, FitOptions* options) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) throw Error("--init: expected name=value, got '" + assignment + "'");
  const std::string name = assignment.substr(0, eq);
  std::vector<double> values;
  std::string_view rest = std::string_view(assignment).substr(eq + 1);
  while (true) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    const std::optional<double> v = parse_finite(item);
    if (!v) {
      throw Error("--init " + name + ": '" + std::string(item) + "' is not a finite number");
    }
    values.push_back(*v);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  try {
    set_initial_value(name, values, model, options);
  } catch (const Error& e) {
    throw Error("--init " + name + ": " + e.what());
  }
}

}  // namespace anisofit::app
