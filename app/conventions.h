// The grammar every command follows, in one place (README "One grammar"; `anisofit help`
// prints kGrammar):
//   - results on standard output; progress, notes ("wrote FILE") and warnings on standard
//     error; --quiet drops the progress and notes, never a warning or an error;
//   - --json prints the command's JSON document on standard output instead of its text
//     summary; --json-out FILE writes the document to FILE ('-' is standard output, as --json);
//   - '-' is standard output for an output a stream can carry and standard input for an
//     input; an output that is a folder (a report) refuses '-' with a sentence;
//   - an output whose extension names another format than the one written is refused.
#pragma once

#include <CLI/CLI.hpp>
#include <initializer_list>
#include <string>
#include <string_view>

namespace anisofit::app {

extern const char* const kGrammar;

// --json and --json-out FILE. `legacy_file`: the command once took --json FILE (fit,
// stability); that spelling still works, as --json-out FILE with a deprecation warning.
struct JsonRequest {
  bool print = false;  // the JSON on standard output (--json, or --json-out -)
  std::string file;    // a file to write the JSON to (never "-")
  std::string given;   // --json's value as typed (legacy spelling only)
  CLI::Option* flag = nullptr;
  CLI::Option* out = nullptr;
  bool legacy_file = false;

  bool wanted() const { return print || !file.empty(); }
};

void add_json_options(CLI::App* cmd, JsonRequest* json, const std::string& document,
                      bool legacy_file = false);

// After parsing: settles --json / --json-out into `print` and `file`, saying on standard
// error that `--json FILE` is deprecated. `positional`, when given, is the command's one
// required input: `fit --json s.csv` (CLI11 gave s.csv to --json) means that input.
void settle_json_options(JsonRequest* json, std::string* positional = nullptr);

// Refuses (Error) an output whose extension names a format other than the one `option`
// writes: `writes` are the extensions that are honoured (".csv"); "-", a stream, no extension
// or one that names no format are accepted. `what` says what is written ("CSV samples").
void check_output_format(const std::string& option, const std::string& path,
                         std::initializer_list<std::string_view> writes, std::string_view what);

// Refuses '-' for a folder output, with the sentence of the grammar.
void refuse_stream_folder(const std::string& option, const std::string& path);

// An output's name in a note: "standard output" for "-".
std::string shown_path(const std::string& path);

// A warning line on standard error, as every command writes it.
void warn(const std::string& message);

}  // namespace anisofit::app
