// Writing output files without ever leaving a half-written one behind, and without damaging
// what is not ours to replace.
//
// The rules every command keeps for a path it writes (README "Outputs"):
//   - "-" is standard output.
//   - A new path or an existing regular file is written to a temporary and renamed into place,
//     so a reader sees the old file or the new one, never part of one. The temporary is an
//     unnamed O_TMPFILE in the destination's folder where the file system supports it (a
//     killed run then leaves nothing); elsewhere a named .NAME.anisofit-partial-PID-N that a
//     fatal signal removes (io/cleanup.h) and that the next run in the folder cleans if the
//     process was killed outright. An existing file keeps its permission bits.
//   - A symlink is resolved (the whole chain) and its target is replaced, in the target's own
//     folder; the link stays a link.
//   - An existing character device or FIFO is written to in place, as cp would, once the
//     whole output is complete (it is built in a temporary file first); a socket, a block
//     device or a directory is refused.
// Side files (a manifest beside its samples) are only made for regular destinations
// (is_stream_output).
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace anisofit {

// Checks, before any work, that `path` can be written under the rules above: "-", an existing
// character device or FIFO, or a regular file (new or existing) in an existing, writable
// folder. Throws Error naming `path` (and `what`, e.g. "--json", when given) otherwise.
void check_output_path(const std::string& path, const std::string& what = "");

// True for "-" and for paths that are (after symlinks) a character device or a FIFO.
bool is_stream_output(const std::string& path);

// Throws Error if `output` and `input` are the same file: same device and inode when both
// exist (symlinks and hard links included), or the same resolved path. "-" as input (standard
// input) and "-" as output (standard output) are different. `what` names the output's option.
// True if `a` and `b` name the same file (as refuse_output_over_input decides it).
bool same_file(const std::string& a, const std::string& b);

void refuse_output_over_input(const std::string& output, const std::string& input,
                              const std::string& what);

// Checks before any work that every output can be written (check_output_path), that none of
// them is one of the inputs (refuse_output_over_input), and that no two name the same file.
// outputs: (what, path) pairs, `what` naming the output in a refusal ("--json", "out"); empty
// paths are skipped.
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::string>& inputs);

class AtomicPath {
 public:
  // Claims the destination: checks it (check_output_path) and creates the temporary.
  explicit AtomicPath(std::string destination);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  // Where to write (for libraries that take a file name, e.g. OpenEXR or OpenCV). Opening it
  // for writing (truncating) is allowed; it may be a /proc/self/fd path.
  const std::string& temp_path() const { return temp_; }
  const std::string& destination() const { return destination_; }
  // Puts the written file into place (rename, or a copy into a stream destination). Throws
  // Error on failure; the destination is then as it was.
  void commit();

 private:
  void commit_regular();
  void commit_stream();

  std::string destination_;  // as given
  std::string target_;       // after symlinks; empty for "-"
  bool stream_ = false;
  int fd_ = -1;             // the O_TMPFILE, or -1 with a named temporary
  std::string temp_;        // what temp_path() returns
  std::string named_temp_;  // a named temporary to remove, if any
  int debris_slot_ = -1;
  bool committed_ = false;
};

// Holds an exclusive lock (flock) on the folder of `path_in_folder` while it lives, so that
// outputs written as a group (samples and their manifest, a report folder's swap) by
// concurrent runs into the same folder are committed one group after the other, never
// interleaved. `on_wait`, if given, is called once before waiting when another process holds
// the lock.
class FolderLock {
 public:
  explicit FolderLock(const std::string& path_in_folder, const std::function<void()>& on_wait = {});
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Lets `writer` fill the temporary of `path` and checks the stream, without committing (for
// files committed together, e.g. samples and their manifest). Throws Error naming the
// destination if anything fails.
void write_temporary(const AtomicPath& path, const std::function<void(std::ostream&)>& writer);

// Opens a temporary file, lets `writer` fill the stream, checks the stream, then commits.
// Throws Error naming the destination if anything fails.
void write_file_atomically(const std::string& destination,
                           const std::function<void(std::ostream&)>& writer);

// Creates a directory and its parents if missing. Throws Error if that fails.
void ensure_directory(const std::string& path);

}  // namespace anisofit
