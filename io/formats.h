// Every sample file format anisofit reads, behind one function: read_dataset().
//
// Formats (docs/formats.md describes each layout, its units and its errors):
//   csv    anisofit's own samples (io/csv.h)                          *.csv
//   utia   UTIA anisotropic BRDF database table, float64 (io/utia.h)  *.bin
//   alta   ALTA text data, #DIM/#PARAM_IN/#PARAM_OUT (io/alta.h)      *.alta *.data *.txt
//   astm   ASTM E1392 (Cornell style) text (io/astm.h)                *.astm
//   merl   MERL isotropic binary, 90 x 90 x 180 float64 (io/merl.h)   *.binary *.merl
//   mit    MIT anisotropic .dat, Ngan et al. 2005 (io/mit.h)          *.dat
//   rgl    RGL material database tensor file, Dupuy and Jakob 2018    *.bsdf
//          (io/rgl.h)
// The format comes from ReadOptions::format when given, else from the file: by its extension,
// except that a .dat file is ALTA text or MIT binary by what it holds, and a file whose
// extension names no format is recognised by its content (sniff_format). A reader that refuses
// a file that looks like another format says which, and the --format that reads it.
//
// The fit domain is chosen while reading, for every format, so that a large table is never
// held twice: a sample whose theta_i or theta_o exceeds max_theta_deg, or whose angular region
// (samples/regions.h) is excluded, is not kept; of the samples left, every subsample-th is
// kept (the first, the (N+1)-th, ...). ReadReport says what was used and what it left.
//
// Errors a file can hold are thrown as anisofit::Error naming the file and, for text formats,
// the line ("FILE:LINE: message"); for binary formats the byte offset or the cell. Nothing is
// returned then.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "brdf/frame.h"
#include "brdf/params.h"
#include "io/csv.h"
#include "samples/dataset.h"
#include "samples/regions.h"

namespace anisofit {

enum class SampleFormat { kCsv, kUtia, kAlta, kAstm, kMerl, kMit, kRgl };

std::string_view format_name(SampleFormat f);
// "csv", "utia", "alta", "astm", "merl", "mit", "rgl"; throws Error listing them otherwise.
SampleFormat format_from_name(std::string_view name);
// By the extension of `path` (case-insensitive); throws Error naming the extensions known.
SampleFormat format_from_path(const std::string& path);
// What the file's first bytes hold, when they are one format's: RGL's "tensor_file" magic,
// OpenEXR's magic (a UTIA image), a MERL or MIT header whose dimensions give the file's size,
// the UTIA .bin's size, ALTA's #DIM / #PARAM_IN header, ASTM's NUM_POINTS / VARS keywords, or
// a CSV header row naming theta_i. Nothing when the file cannot be read or holds none of them.
std::optional<SampleFormat> sniff_format(const std::string& path);
// The format read_dataset reads `path` in: `given` (a --format name) when not empty, else by
// the file as described at the top. Throws Error naming the file when nothing tells it.
SampleFormat format_of_file(const std::string& path, std::string_view given);
// What a file the reader of `tried` refused looks like, as a sentence to append to the
// refusal ("; the file looks like ALTA text: read it with --format alta"), or "".
std::string format_mixup_hint(const std::string& path, SampleFormat tried);
// The names accepted by --format, comma-separated, for help texts.
std::string format_names();

// How the values of a UTIA table are encoded (docs/formats.md says why linear is the default).
enum class ValueEncoding { kLinear, kSrgb };
ValueEncoding encoding_from_name(std::string_view name);  // "linear" | "srgb"; throws Error

// The unit of the angles of an ALTA or ASTM file: radians, as both formats define them, or
// degrees for files written in degrees (--angles degrees). CSV files hold degrees by their
// definition; the angles of UTIA, MERL and MIT tables come from their layout.
enum class AngleUnit { kRadians, kDegrees };
AngleUnit angle_unit_from_name(std::string_view name);  // "radians" | "degrees"; throws Error
std::string_view angle_unit_name(AngleUnit unit);

// Why `value`, an angle of a file read in `unit`, cannot be an angle in that unit; empty when
// it can. A polar angle (theta) is at most pi (180 degrees: past 90 the direction is below the
// surface, a row counted and not kept), any other angle at most 2 pi (360 degrees) in
// magnitude, each with 1 % to spare for rounding. Degrees read as radians fail this at once (a
// theta of 30 is past pi); the reason names the option that reads the other unit. `what` names the
// value ("field 3", "theta_i").
std::string angle_refusal(std::string_view what, double value, bool polar, AngleUnit unit);

// An angle read in `unit`, in radians.
double radians_from(double value, AngleUnit unit);

struct DomainOptions {
  std::size_t subsample = 1;    // keep every N-th sample of those in the domain (N >= 1)
  double max_theta_deg = 90.0;  // keep samples with theta_i and theta_o <= this
  std::vector<Region> exclude;  // regions not kept
};
// "retro", "specular", "grazing_same_side", "other" (comma-separated lists accepted by the
// command line are split by the caller); throws Error naming the regions.
Region region_from_name(std::string_view name);
// True when the domain keeps every sample (the defaults).
bool keeps_everything(const DomainOptions& domain);
// Refuses subsample = 0 and max_theta_deg outside (0, 90]. Throws Error naming the option.
void validate(const DomainOptions& domain);

struct ReadOptions {
  std::string format;  // empty: by extension
  ValueEncoding encoding = ValueEncoding::kLinear;
  AngleUnit angles = AngleUnit::kRadians;  // ALTA and ASTM only
  DomainOptions domain;
  int threads = 0;  // threads that parse a CSV file (<= 0: every core)
  // Also the SHA-256 of the file (ReadReport::sha256): of the bytes a CSV reader reads, as it
  // reads them; the other formats' files are read for it again. Not for standard input.
  bool sha256 = false;
};

struct ReadReport {
  std::string format;               // format_name of what was read
  std::size_t records = 0;          // cells or rows in the file
  std::size_t unmeasured = 0;       // cells the file marks as not measured (not kept)
  std::size_t below_horizon = 0;    // cells with a direction at or below the surface (not kept)
  std::size_t negative_values = 0;  // negative values kept as they are (noise around zero)
  std::size_t offered = 0;          // samples in the file with both directions above the surface
  std::size_t beyond_max_theta = 0, excluded_by_region = 0, skipped_by_subsample = 0;
  std::size_t kept = 0;                    // samples in the Dataset
  std::string domain;                      // the fit domain and what it left, in words
  std::vector<std::string> warnings;       // worth showing the user
  std::vector<std::string> comments;       // header text of the file (csv comments, astm keys)
  std::vector<std::string> checks;         // what the reader measured of the file (rgl)
  std::string sha256;                      // with ReadOptions::sha256, of a regular file
  std::vector<std::string> notes() const;  // domain, checks, then warnings, for reports
};

// Reads `path` in the chosen format into a Dataset, keeping the samples of the domain.
// report may be null. Throws Error (file, line or cell) and returns nothing on any error,
// including a domain that leaves no sample.
Dataset read_dataset(const std::string& path, const ReadOptions& options,
                     ReadReport* report = nullptr);

// A measurement as a function of the directions, with its format's own interpolation between
// the file's nodes: the BRDF (1/sr, `channels` values) for light l and view v, local unit
// vectors, 0 where either is at or below the surface.
struct MeasuredFunction {
  std::string format;         // format_name
  std::string interpolation;  // in words, for a chart's legend or a note
  int channels = 3;
  std::function<std::array<double, 3>(const Vec3<double>& l, const Vec3<double>& v)> brdf;
};
// The function of `path` when its format defines one anisofit implements (rgl); nothing for
// the other formats, whose files are samples without an interpolation of their own. Throws
// Error as read_dataset does for a file of that format it cannot read.
std::optional<MeasuredFunction> open_measured_function(const std::string& path,
                                                       const ReadOptions& options);

// Writes the samples of `data` (any format) as a CSV sample file, atomically: the columns of
// write_samples_csv (io/csv.h), then the model's columns of annotate_samples_csv: intensity
// and brdf_model (one-channel model) or their _r, _g, _b forms, in model units and 1/sr; at
// theta_i = 90 the model BRDF cell is empty. comment_lines open the file as "# " lines.
// Returns the counts annotate_samples_csv reports. Throws Error (nothing written) if a value
// cannot be written.
CsvAnnotateReport write_annotated_dataset_csv(const std::string& out_path, const Dataset& data,
                                              const ModelParams& model,
                                              const std::vector<std::string>& comment_lines = {});

// Where a reader puts its samples: applies the domain, counts, and builds the Dataset.
class SampleSink {
 public:
  SampleSink(Dataset* data, const DomainOptions& domain, ReadReport* report);
  // Offers one sample (angles in degrees, theta in [0, 90]; values and sigmas hold
  // data->channels numbers; sigmas null unless data->has_sigma). Returns true if kept.
  bool add(double theta_i, double phi_i, double theta_o, double phi_o, const double* values,
           const double* sigmas = nullptr);
  // Offers a sample given by local unit directions (light l, view v). Directions at or below
  // the surface are counted in ReadReport::below_horizon and not kept.
  bool add_directions(const Vec3<double>& l, const Vec3<double>& v, const double* values,
                      const double* sigmas = nullptr);
  // Fills ReadReport::domain and kept; throws Error naming `path` if nothing was kept.
  void finish(const std::string& path);

 private:
  void drop_last();
  Dataset* data_;
  DomainOptions domain_;
  ReadReport* report_;
  std::size_t in_domain_ = 0;
};

// Binary files: the size of `path` in bytes, and `count` bytes of it from `offset` into
// `dst`. Both throw Error naming the file when it cannot be read or is shorter.
std::uint64_t file_size(const std::string& path);
void read_bytes(const std::string& path, std::uint64_t offset, void* dst, std::size_t count);

// Text files: the whole file (throws Error naming it when it cannot be read), and the
// fields of one line separated by any of `separators` (empty fields between two separators
// are dropped, so runs of spaces or tabs count as one). A trailing '\r' is not part of a field.
std::string read_text_file(const std::string& path);
std::vector<std::string_view> split_fields(std::string_view line, std::string_view separators);

// A polar angle in radians (or in `unit`) as degrees for the Dataset: values within 1e-9 deg
// of 90 become exactly 90. Returns false for angles beyond 90 deg (below the surface).
bool theta_degrees_from_radians(double theta_rad, double* theta_deg);
bool theta_degrees_from(double theta, AngleUnit unit, double* theta_deg);

}  // namespace anisofit
