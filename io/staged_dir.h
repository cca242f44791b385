// A folder of outputs that replaces its destination as a whole, without ever losing a file
// that is not the output's own.
//
// The files are written into a staging folder beside the destination DIR (in DIR's parent,
// named .DIR.anisofit-partial-PID-N; until commit() it holds only the output's own files, so
// a fatal signal removes it and the next run cleans it up if the process was killed
// outright: io/cleanup.h). commit() then puts it in place:
//   - under a lock on DIR's parent (io/atomic_file.h FolderLock), so two runs writing into
//     the same folder commit one after the other;
//   - a new DIR appears with one rename;
//   - an existing DIR is swapped with the staging folder by renameat2(RENAME_EXCHANGE), so a
//     reader sees the old set of files or the new one, never a mix. Entries of DIR that the
//     output does not own (not made by it, not listed as replaced) are carried over into the
//     new DIR first: files by hard link (a copy where links fail), symbolic links copied,
//     folders by rename. After the exchange the old DIR (now under the staging name) is
//     settled: the output's own old files are removed, anything else in it (an entry that
//     another process made in DIR during the swap) is moved into the new DIR, a file that is
//     also in the new DIR (the same inode) is dropped, and whatever cannot be put back is
//     kept in a visible folder DIR.anisofit-kept-PID-N beside DIR, never deleted.
//   - From the first carried entry to the end of the settling, fatal signals are held off
//     (io/cleanup.h SignalHold), and a journal .DIR.anisofit-swap-PID-N in the parent names
//     the destination, the staging folder and the output's own names, so that the next run
//     writing into the parent of a run killed outright (SIGKILL) settles its staging folder
//     the same way (recover_interrupted_swap) instead of deleting it.
// Where the file system cannot exchange two names, the carried entries go back and the
// output's files are moved in one by one (each rename atomic), as a last resort.
// A DIR that is a symlink to a folder is resolved; the link stays.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace anisofit {

// Checks before any work that `dir` can receive a staged output: an existing folder, or a
// path that does not exist yet, whose nearest existing ancestor is a writable folder (the
// staging folder goes into DIR's parent). Throws Error naming `what` and `dir` otherwise.
void check_output_folder(const std::string& dir, const std::string& what);

// Names of an earlier output in DIR that must not be carried over, read from DIR (for
// example from its report.json) once DIR is locked.
using ReplacedNames = std::function<std::vector<std::string>(const std::string& dir)>;

class StagedDir {
 public:
  // Checks that `dir` is a folder or does not exist (its parent is created if missing),
  // settles the interrupted swaps of dead processes in the parent, and creates the staging
  // folder. Throws Error naming `dir` otherwise.
  explicit StagedDir(const std::string& dir);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  std::string path() const { return staging_.string(); }
  std::string file(const std::string& name) const { return (staging_ / name).string(); }

  // Puts the staging folder in place of DIR. `made`: the names written into the staging
  // folder (files), in the order they should appear if they must be moved one by one;
  // `replaced`: names of an earlier output in DIR that are removed with it. `on_wait` is
  // called once if another run holds the lock on DIR's parent (the commit then waits).
  // Throws Error on failure (DIR is then as it was, apart from the one-by-one fallback).
  void commit(const std::vector<std::string>& made, const ReplacedNames& replaced,
              const std::function<void()>& on_wait = {});
  void commit(const std::vector<std::string>& made, const std::vector<std::string>& replaced) {
    commit(made, [&](const std::string&) { return replaced; });
  }

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  int debris_slot_ = -1;
};

// True for a journal name (.DIR.anisofit-swap-PID-N); its PID in `pid`.
bool is_swap_journal_name(const std::string& name, long* pid);

// Settles the swap a dead process left behind, from its journal (a path in DIR's parent):
// the staging folder's own files removed, every other entry put back into DIR (or, where
// that name is taken by something else, kept in a visible DIR.anisofit-kept-PID-N), the
// journal removed. A journal cut short (the run died while writing it, before anything was
// carried) means the staging folder holds only the output's files: it is removed. Errors are
// ignored: what cannot be settled stays where it is, for the next run.
void recover_interrupted_swap(const std::string& journal_path);

}  // namespace anisofit
