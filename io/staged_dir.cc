#include "io/staged_dir.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/cleanup.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

fs::path strip_trailing_separators(const std::string& dir) {
  std::string s = dir;
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return fs::path(s);
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

constexpr const char* kPartialMarker = ".anisofit-partial-";
constexpr const char* kSwapMarker = ".anisofit-swap-";
constexpr const char* kJournalFormat = "anisofit-swap-journal";

// The journal of a staging folder: .DIR.anisofit-partial-PID-N -> .DIR.anisofit-swap-PID-N.
fs::path journal_for(const fs::path& staging) {
  std::string name = staging.filename().string();
  const std::size_t at = name.rfind(kPartialMarker);
  name.replace(at, std::string(kPartialMarker).size(), kSwapMarker);
  return staging.parent_path() / name;
}

// A visible, free name beside `target` for what a swap could not put back.
fs::path kept_name_for(const fs::path& target) {
  const std::string base =
      target.filename().string() + ".anisofit-kept-" + std::to_string(::getpid()) + "-";
  for (int n = 0;; ++n) {
    const fs::path p = target.parent_path() / (base + std::to_string(n));
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 && errno == ENOENT) return p;
  }
}

bool same_symlink(const fs::path& a, const fs::path& b) {
  std::error_code e1, e2;
  return fs::is_symlink(fs::symlink_status(b, e2)) &&
         fs::read_symlink(a, e1) == fs::read_symlink(b, e2) && !e1 && !e2;
}

// Puts every entry of `from` (a staging folder before the exchange, or the old DIR after it)
// where it belongs: the output's own files (`ours`) are removed; an entry whose name is free
// in `target` is moved there (a carried folder going back, or an entry another process made
// in DIR during the swap); a file that `target` holds too (the same inode, or a symbolic
// link with the same text) is dropped. `from` is then removed if empty, else renamed to a
// visible DIR.anisofit-kept-PID-N beside `target`: nothing that is not ours is deleted.
void settle(const fs::path& from, const fs::path& target, const std::vector<std::string>& ours) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec)) {
    names.push_back(it->path().filename().string());
  }
  for (const std::string& name : names) {
    const fs::path entry = from / name, there = target / name;
    struct stat st {};
    if (::lstat(entry.c_str(), &st) != 0) continue;
    const bool folder = S_ISDIR(st.st_mode);
    if (!folder && contains(ours, name)) {
      ::unlink(entry.c_str());
      continue;
    }
    if (::renameat2(AT_FDCWD, entry.c_str(), AT_FDCWD, there.c_str(), RENAME_NOREPLACE) == 0) {
      continue;
    }
    struct stat tst {};
    if (folder || ::lstat(there.c_str(), &tst) != 0) continue;  // kept
    const bool same_inode = st.st_dev == tst.st_dev && st.st_ino == tst.st_ino;
    if (same_inode || (S_ISLNK(st.st_mode) && same_symlink(entry, there))) ::unlink(entry.c_str());
  }
  if (::rmdir(from.c_str()) != 0 && errno != ENOENT) {
    ::rename(from.c_str(), kept_name_for(target).c_str());
  }
}

void write_journal(const fs::path& journal, const fs::path& target, const fs::path& staging,
                   const std::vector<std::string>& ours) {
  const nlohmann::json j = {{"format", kJournalFormat},
                            {"version", 1},
                            {"target", target.string()},
                            {"staging", staging.string()},
                            {"ours", ours}};
  const std::string text = j.dump() + "\n";
  const int fd = ::open(journal.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
  bool ok = fd >= 0;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  if (fd >= 0 && ::close(fd) != 0) ok = false;
  if (!ok) {
    const int e = errno;
    ::unlink(journal.c_str());
    throw Error("cannot move the output into '" + target.string() + "': cannot write '" +
                journal.string() + "': " + std::generic_category().message(e));
  }
}

}  // namespace

void check_output_folder(const std::string& dir, const std::string& what) {
  if (dir.empty()) throw Error(what + ": empty path");
  fs::path target = strip_trailing_separators(dir);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw Error("cannot write into " + what + " '" + dir + "': it exists and is not a directory");
  }
  fs::path parent = fs::absolute(target, ec).parent_path();
  while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
  if (parent.empty() || !fs::is_directory(parent, ec)) {
    throw Error("cannot write into " + what + " '" + dir + "': '" + parent.string() +
                "' is not a directory");
  }
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    throw Error("cannot write into " + what + " '" + dir + "': cannot create files in '" +
                parent.string() + "': " + std::generic_category().message(errno));
  }
}

StagedDir::StagedDir(const std::string& dir) {
  fs::path target = strip_trailing_separators(dir);
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path resolved = fs::canonical(target, ec);
    if (!ec) target = resolved;
  }
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw Error("cannot write into '" + dir + "': it exists and is not a directory");
  }
  target_ = fs::absolute(target, ec);
  if (ec) target_ = target;
  const fs::path parent = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  ensure_directory(parent.string());
  clean_leftovers(parent.string());
  // Created with the usual permissions (unlike mkdtemp's 0700): it becomes DIR.
  for (int attempt = 0; attempt < 100 && staging_.empty(); ++attempt) {
    const fs::path candidate = partial_name_for(target_.string());
    if (::mkdir(candidate.c_str(), 0777) == 0) {
      staging_ = candidate;
    } else if (errno != EEXIST) {
      throw Error("cannot write into '" + dir + "': cannot create a folder in '" + parent.string() +
                  "': " + std::generic_category().message(errno));
    }
  }
  if (staging_.empty()) throw Error("cannot write into '" + dir + "': no free staging name");
  debris_slot_ = register_debris(staging_.string(), true);
}

StagedDir::~StagedDir() {
  std::error_code ec;
  // Until commit() carries anything, the staging folder holds only the output's own files.
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  unregister_debris(debris_slot_);
}

void StagedDir::commit(const std::vector<std::string>& made, const ReplacedNames& replaced_names,
                       const std::function<void()>& on_wait) {
  const FolderLock lock(target_.string(), on_wait);  // DIR's parent
  test_stop_point("swap-locked");
  auto done = [&] {
    unregister_debris(debris_slot_);
    debris_slot_ = -1;
    staging_.clear();
  };
  if (::rename(staging_.c_str(), target_.c_str()) == 0) {  // DIR did not exist (or was empty)
    done();
    return;
  }
  const int rename_error = errno;
  std::error_code ec;
  if (!fs::is_directory(target_, ec)) {
    throw Error("cannot move the output into '" + target_.string() +
                "': " + std::generic_category().message(rename_error));
  }
  const std::vector<std::string> replaced =
      replaced_names ? replaced_names(target_.string()) : std::vector<std::string>{};
  std::vector<std::string> ours = made;
  for (const std::string& r : replaced) {
    if (!contains(ours, r)) ours.push_back(r);
  }

  // From here until the staging folder is settled, user entries may live in it: no signal
  // may remove it, and the journal lets the next run settle it after a SIGKILL.
  const SignalHold hold;
  const fs::path journal = journal_for(staging_);
  write_journal(journal, target_, staging_, ours);
  test_stop_point("swap-journal");
  auto finish = [&](const std::vector<std::string>& own) {
    settle(staging_, target_, own);
    test_stop_point("swap-settled");
    ::unlink(journal.c_str());
    done();
  };

  // Carry over what is not ours: files by hard link (or copy), folders by rename.
  std::vector<fs::directory_entry> entries;
  for (fs::directory_iterator it(target_, ec), end; !ec && it != end; it.increment(ec)) {
    entries.push_back(*it);
  }
  bool carried_any = false;
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    if (contains(ours, name) || is_partial_name(name)) continue;
    const fs::path to = staging_ / name;
    std::error_code e;
    if (entry.is_directory(e) && !entry.is_symlink(e)) {
      fs::rename(entry.path(), to, e);
    } else if (entry.is_symlink(e)) {
      fs::copy_symlink(entry.path(), to, e);
    } else {
      fs::create_hard_link(entry.path(), to, e);
      if (e) {
        e.clear();
        fs::copy_file(entry.path(), to, e);
      }
    }
    if (e) {
      finish(made);  // the carried entries go back, the new files with the staging folder
      throw Error("cannot carry '" + name + "' over into the new '" + target_.string() +
                  "': " + e.message());
    }
    if (!carried_any) test_stop_point("swap-carrying");
    carried_any = true;
  }
  test_stop_point("swap-carried");
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    test_stop_point("swap-exchanged");
    finish(ours);  // staging_ now names the old DIR
    return;
  }
  // No exchange on this file system: the output's files are moved in one by one (each
  // rename atomic), then the carried entries go back.
  for (const std::string& f : made) {
    fs::rename(staging_ / f, target_ / f, ec);
    if (ec) {
      finish(made);
      throw Error("cannot move '" + f + "' into '" + target_.string() + "': " + ec.message());
    }
  }
  for (const std::string& f : replaced) {
    if (!contains(made, f)) fs::remove(target_ / f, ec);
  }
  finish({});
}

bool is_swap_journal_name(const std::string& name, long* pid) {
  // The same shape as a partial name, with the swap marker.
  const std::size_t at = name.rfind(kSwapMarker);
  if (name.empty() || name[0] != '.' || at == std::string::npos || at == 0) return false;
  std::string as_partial = name;
  as_partial.replace(at, std::string(kSwapMarker).size(), kPartialMarker);
  if (!is_partial_name(as_partial)) return false;
  if (pid != nullptr) *pid = std::stol(name.substr(at + std::string(kSwapMarker).size()));
  return true;
}

void recover_interrupted_swap(const std::string& journal_path) {
  const fs::path journal(journal_path);
  const fs::path parent = journal.parent_path().empty() ? fs::path(".") : journal.parent_path();
  std::string partial = journal.filename().string();
  partial.replace(partial.rfind(kSwapMarker), std::string(kSwapMarker).size(), kPartialMarker);
  const fs::path staging = parent / partial;
  nlohmann::json j;
  {
    std::ifstream in(journal);
    j = nlohmann::json::parse(in, nullptr, false);
  }
  const bool whole = j.is_object() && j.value("format", "") == kJournalFormat &&
                     j.contains("target") && j["target"].is_string() && j.contains("ours") &&
                     j["ours"].is_array();
  std::error_code ec;
  if (!whole) {
    // Cut short while being written: nothing had been carried yet.
    fs::remove_all(staging, ec);
  } else {
    std::vector<std::string> ours;
    for (const nlohmann::json& n : j["ours"]) {
      if (n.is_string()) ours.push_back(n.get<std::string>());
    }
    struct stat st {};
    if (::lstat(staging.c_str(), &st) == 0) settle(staging, j["target"].get<std::string>(), ours);
  }
  struct stat st {};
  if (::lstat(staging.c_str(), &st) != 0) ::unlink(journal.c_str());
}

}  // namespace anisofit
