// Sample files in CSV (docs/sample-format.md is the user-facing description).
//
// A file is a header row naming the columns, in any order, then one data row per sample:
//   theta_i, phi_i, theta_o, phi_o   degrees; theta in [0, 90], phi any finite value
//                                    (phi = 0 along the nominal scratch direction)
//   brdf                             1/sr, one channel; or brdf_r, brdf_g, brdf_b (RGB)
//   sigma                            optional, standard deviation of brdf (1/sr, > 0);
//                                    sigma_r, sigma_g, sigma_b with RGB values
// Lines whose first non-blank character is '#' are comments, anywhere; blank lines are
// skipped. Cells are separated by ',' and trimmed of spaces and tabs; there is no quoting.
// Other columns are ignored (listed in the report as a warning). Line ends are "\n" or
// "\r\n"; a final line without a line end is read if complete.
//
// Every error a file can hold is refused with anisofit::Error("FILE:LINE:COLUMN: message"),
// LINE and COLUMN counted from 1, COLUMN in bytes from the start of the line: missing,
// duplicate or inconsistent columns (brdf_r and brdf_g without brdf_b, brdf with brdf_r, a
// single sigma with RGB values), a cell that is empty or not a number, NaN or infinity, theta
// outside [0, 90], a row with the wrong number of cells, a truncated last line, sigma <= 0,
// an empty file or a file without data rows. Negative BRDF values are kept and counted.
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "brdf/params.h"
#include "samples/dataset.h"

namespace anisofit {

struct CsvReadReport {
  std::size_t data_rows = 0;
  std::size_t comment_lines = 0;
  std::size_t negative_values = 0;           // BRDF cells < 0 (kept as they are)
  std::vector<std::string> ignored_columns;  // unknown header names, in file order
  std::vector<std::string> comments;         // text of '#' lines, '#' and one space removed
  // Messages worth showing the user ("FILE:LINE:COLUMN: ..." for ignored columns).
  std::vector<std::string> warnings;
  // With hash_file: the SHA-256 of the file's bytes as they were read (64 hex digits).
  std::string sha256;
};

// Reads a sample file into a Dataset (directions converted once, as Dataset::add_sample
// does). Reads in large blocks of whole lines and parses them in place: a block of a regular
// file (standard input redirected from one included) on `threads` threads (<= 0: every
// core), split at line ends, each part into its own rows of arrays reserved once for the
// whole file; of a pipe or a device in the calling thread. The result and the error (the
// first in the file) are the same whatever the thread count and the kind of file; memory is
// that of the Dataset. report may be null. With hash_file (and a report), report->sha256 is
// the SHA-256 of every byte read, computed as the blocks are read (the next block's hash
// beside the parsing of this one), not by reading the file again. Throws Error as described
// above, or when the file cannot be read.
Dataset read_samples_csv(const std::string& path, CsvReadReport* report = nullptr, int threads = 0,
                         bool hash_file = false);

// Writes a Dataset as a sample file, atomically (io/atomic_file.h): comment lines first (each
// prefixed "# "; embedded line breaks start new comment lines), then the header
// theta_i,phi_i,theta_o,phi_o,brdf[,sigma] (or the _r,_g,_b columns for RGB), then the rows.
// Numbers are written in the shortest form that reads back to the same double, so
// read_samples_csv returns bit-identical values. Throws Error, and writes nothing, if a
// value would not read back (NaN, infinity, theta outside [0, 90], sigma <= 0).
void write_samples_csv(const std::string& path, const Dataset& data,
                       const std::vector<std::string>& comment_lines = {});
// The same into a stream, for a caller that commits the file itself (a pair of files,
// io/atomic_file.h AtomicPath); `name` is the destination a refusal names. Throws Error before
// writing anything for a value that would not read back.
void write_samples_csv(std::ostream& out, const std::string& name, const Dataset& data,
                       const std::vector<std::string>& comment_lines = {});

struct CsvAnnotateReport {
  std::size_t data_rows = 0;
  std::size_t negative_values = 0;      // negative measured BRDF cells, when present
  std::size_t undefined_brdf_rows = 0;  // rows at theta_i = 90: brdf_model left empty
  std::vector<std::string> warnings;
};

// Streams a sample file and writes it to out_path (atomically) with the model's values
// appended to every data row: columns intensity and brdf_model (one channel) or
// intensity_r, intensity_g, intensity_b, brdf_model_r, brdf_model_g, brdf_model_b (RGB
// model), intensity in model units, brdf_model = intensity / cos theta_i in 1/sr. At
// theta_i = 90 the model BRDF is undefined and its cells are left empty. Comments, blank
// lines, other columns and the original cell text are kept. The input must have the four
// angle columns; BRDF and sigma columns are optional but validated when present. Input
// and output may be the same file. Throws Error as read_samples_csv does, when the input
// already has one of the columns to be added, and (nothing written) when a model value is
// not finite (a BRDF = intensity / cos theta_i that overflows a hair from grazing).
CsvAnnotateReport annotate_samples_csv(const std::string& in_path, const std::string& out_path,
                                       const ModelParams& model);

}  // namespace anisofit
