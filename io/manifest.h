// The manifest synth writes beside its samples (FILE.csv -> FILE.json) records the SHA-256 of
// the samples file it describes ("samples_sha256"), so that a pair written by two different
// runs is told apart from a true pair.
#pragma once

#include <string>

namespace anisofit {

// A warning sentence if a manifest beside `samples_path` (same name, .json) names this file
// and records a different SHA-256; empty when there is no such manifest or it matches.
std::string manifest_mismatch(const std::string& samples_path);

}  // namespace anisofit
