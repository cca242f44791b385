// Batches of materials for `anisofit compare A B C ... --out DIR` (docs/batch.md):
// each material is compared into DIR/<name>/ (report/report.h), and DIR/index.html (one row a
// material: selected model, key parameters, where the models part, a thumbnail render) and
// DIR/summary.csv and DIR/summary.json (the same rows) are made from the materials' report.json
// files.
//
// A material whose report is complete and current (DIR/<name>/report.json exists, was made
// by the same command line and records the sample file's size and SHA-256 as they are now)
// is skipped; one whose report.json names another kind of document or a newer version is
// kept, and the material fails. Materials can be
// split between tasks of a scheduler: with task_count > 1 a task compares only the materials
// whose index i (in the sorted list) has i % task_count == task_index and writes no index;
// a final run with merge_only writes the index from the reports the tasks left.
#pragma once

#include <string>
#include <vector>

#include "app/comparison.h"

namespace anisofit::app {

struct BatchRequest {
  std::vector<std::string> inputs;  // files, directories (their sample files), or list files
  std::string out_dir;
  ComparisonRequest base;    // data_path, out_dir and the command line set per material
  std::string options_text;  // the options after DATA --out DIR, for command lines
  int jobs = 1;              // materials compared at once
  int task_index = 0, task_count = 1;
  bool merge_only = false;
};

struct Material {
  std::string name;  // the folder under out_dir: the file stem, made safe and unique
  std::string path;
};

// The materials of the inputs: a directory contributes its files whose extension names a
// format (io/formats.h), sorted; a file ending in .list holds one path a line ('#' comments,
// relative paths from the list's folder). A name is the file's stem with '/' and control
// characters replaced by '_' and no leading dot (never "..", "." or a hidden folder), and
// none of index.html, summary.csv and summary.json; a name taken by an earlier material gets
// "-2", "-3", ... Each name that differs from its stem adds a sentence to `notes`. Throws
// Error for a missing input or an empty result.
std::vector<Material> batch_materials(const std::vector<std::string>& inputs,
                                      std::vector<std::string>* notes = nullptr);

// Runs the batch; before any work, refuses one that would write over an input (its index, its
// summaries or a report's file in DIR/<name>/ being one of the inputs, by device and inode).
// Returns the number of materials that failed (their error is in the index).
// Progress lines and notices name their material; a material's error is a notice. No status
// line: several materials may be compared at once.
int run_batch(const BatchRequest& request, const ComparisonProgress& progress);

}  // namespace anisofit::app
