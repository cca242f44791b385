#include "app/sample_options.h"

#include "app/options.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit::app {

void add_sample_options(CLI::App* cmd, SampleOptionArgs* a) {
  cmd->add_option("--format", a->format,
                  "sample file format: " + format_names() + " (default: by extension)");
  cmd->add_option("--encoding", a->encoding,
                  "UTIA values: linear (default, see docs/formats.md) or srgb")
      ->capture_default_str();
  cmd->add_option("--angles", a->angles,
                  "ALTA and ASTM angles: radians (default, the formats' unit) or degrees")
      ->capture_default_str();
  cmd->add_option("--subsample", a->subsample, "keep every N-th sample of the fit domain")
      ->check(kPositiveWholeNumber)
      ->capture_default_str();
  cmd->add_option("--max-theta", a->max_theta, "keep samples with theta_i and theta_o <= DEG")
      ->capture_default_str();
  cmd->add_option("--exclude", a->exclude,
                  "leave out a region: retro, specular, grazing_same_side, other (repeatable)")
      ->delimiter(',');
}

ReadOptions to_read_options(const SampleOptionArgs& a) {
  ReadOptions o;
  try {  // a refused value is a usage error: status 2
    if (!a.format.empty()) {
      format_from_name(a.format);  // refuses unknown names now, before any reading
      o.format = a.format;
    }
    o.encoding = encoding_from_name(a.encoding);
    o.angles = angle_unit_from_name(a.angles);
    o.domain.subsample = a.subsample;
    o.domain.max_theta_deg = a.max_theta;
    for (const std::string& r : a.exclude) o.domain.exclude.push_back(region_from_name(r));
    validate(o.domain);
  } catch (const Error& e) {
    throw CLI::ValidationError(e.what());
  }
  return o;
}

std::string sample_options_text(const SampleOptionArgs& a) {
  std::string out;
  if (!a.format.empty()) out += " --format " + a.format;
  if (a.encoding != "linear") out += " --encoding " + a.encoding;
  if (a.angles != "radians") out += " --angles " + a.angles;
  if (a.subsample != 1) out += " --subsample " + std::to_string(a.subsample);
  if (a.max_theta != 90.0) out += " --max-theta " + format_exact(a.max_theta);
  for (const std::string& r : a.exclude) out += " --exclude " + r;
  return out;
}

}  // namespace anisofit::app
