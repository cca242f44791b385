// The manifest synth writes beside its samples (FILE.csv -> FILE.json) records the SHA-256 of
// the samples file it describes ("samples_sha256"), so that a pair written by two different
// runs is told apart from a true pair.
//
// synth replaces only a manifest it wrote (README "Outputs"): one whose "format" is
// kManifestFormat and whose "samples_file" is the samples' own name.
#pragma once

#include <string>

namespace anisofit {

inline constexpr const char* kManifestFormat = "anisofit synthetic dataset 1";

// A warning sentence if a manifest beside `samples_path` (same name, .json) names this file
// and records a different SHA-256, or is of a newer schema_version than this anisofit reads
// (io/json_schema.h); empty when there is no such manifest (a JSON of another kind there,
// "schema" naming it, is none) or it matches.
// samples_sha256, when not empty, is the file's SHA-256 already known (ReadReport::sha256 of
// the read): the file is then not read again.
std::string manifest_mismatch(const std::string& samples_path,
                              const std::string& samples_sha256 = "");
// Whether a file lies where the manifest of `samples_path` would (same name, .json): the
// cheap test of whether manifest_mismatch will need the file's SHA-256.
bool manifest_may_lie_beside(const std::string& samples_path);

// Throws Error, in a sentence naming `manifest_path` and why it is kept, unless the path is
// free (nothing there, or a symbolic link to nothing) or holds a manifest of the samples file
// named like `samples_path`: a regular file that is a JSON object with "format"
// kManifestFormat and "samples_file" the samples' file name, and no "schema" of another kind or
// newer "schema_version" (io/json_schema.h). A file of another program, a
// manifest of other samples, a FIFO or a device is never replaced (a FIFO or device is not
// opened). `what` names the samples' option in the sentence ("--out").
void refuse_foreign_manifest(const std::string& manifest_path, const std::string& samples_path,
                             const std::string& what);

}  // namespace anisofit
