// A folder of outputs that replaces its destination as a whole.
//
// The files are written into a staging folder beside the destination DIR (in DIR's parent,
// named .DIR.anisofit-partial-PID-N, removed on a fatal signal and cleaned by the next run if
// the process was killed outright: io/cleanup.h). commit() then puts it in place with one
// rename: a new DIR appears at once; an existing DIR is swapped with the staging folder by
// renameat2(RENAME_EXCHANGE), so a reader sees the old set of files or the new one, never a
// mix, and the old DIR (now under the staging name) is removed. Entries of an existing DIR
// that the caller does not claim (not made by this output and not listed as replaced) are
// carried over into the new DIR first: files by hard link (a copy where links fail), folders
// by rename. Where the file system cannot exchange two names, the files are moved one by one
// (each rename atomic, in the order given), as a last resort.
// A DIR that is a symlink to a folder is resolved; the link stays.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace anisofit {

// Checks before any work that `dir` can receive a staged output: an existing folder, or a
// path that does not exist yet, whose nearest existing ancestor is a writable folder (the
// staging folder goes into DIR's parent). Throws Error naming `what` and `dir` otherwise.
void check_output_folder(const std::string& dir, const std::string& what);

class StagedDir {
 public:
  // Checks that `dir` is a folder or does not exist (its parent is created if missing) and
  // creates the staging folder. Throws Error naming `dir` otherwise.
  explicit StagedDir(const std::string& dir);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  std::string path() const { return staging_.string(); }
  std::string file(const std::string& name) const { return (staging_ / name).string(); }

  // Puts the staging folder in place of DIR. `made`: the names written into the staging
  // folder, in the order they should appear if they must be moved one by one; `replaced`:
  // names of an earlier output in DIR that must not be carried over (removed with it).
  // Throws Error on failure (DIR is then as it was, apart from the one-by-one fallback).
  void commit(const std::vector<std::string>& made, const std::vector<std::string>& replaced);

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  int debris_slot_ = -1;
};

}  // namespace anisofit
