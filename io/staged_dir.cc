#include "io/staged_dir.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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
  target_ = target;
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
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  unregister_debris(debris_slot_);
}

void StagedDir::commit(const std::vector<std::string>& made,
                       const std::vector<std::string>& replaced) {
  std::error_code ec;
  if (::rename(staging_.c_str(), target_.c_str()) == 0) {  // DIR did not exist (or was empty)
    unregister_debris(debris_slot_);
    debris_slot_ = -1;
    staging_.clear();
    return;
  }
  const int rename_error = errno;
  if (!fs::is_directory(target_, ec)) {
    throw Error("cannot move the output into '" + target_.string() +
                "': " + std::generic_category().message(rename_error));
  }
  std::vector<std::string> carried_folders;
  // Carry over what is not ours: files by hard link (or copy), folders by rename.
  std::vector<fs::directory_entry> entries;
  for (fs::directory_iterator it(target_, ec), end; !ec && it != end; it.increment(ec)) {
    entries.push_back(*it);
  }
  for (const fs::directory_entry* it = entries.data(); it != entries.data() + entries.size();
       ++it) {
    const std::string name = it->path().filename().string();
    if (contains(made, name) || contains(replaced, name) || is_partial_name(name)) continue;
    const fs::path to = staging_ / name;
    std::error_code e;
    if (it->is_directory(e) && !it->is_symlink(e)) {
      fs::rename(it->path(), to, e);
      if (!e) carried_folders.push_back(name);
    } else if (it->is_symlink(e)) {
      fs::copy_symlink(it->path(), to, e);
    } else {
      fs::create_hard_link(it->path(), to, e);
      if (e) {
        e.clear();
        fs::copy_file(it->path(), to, e);
      }
    }
    if (e) {
      throw Error("cannot carry '" + name + "' over into the new '" + target_.string() +
                  "': " + e.message());
    }
  }
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    // staging_ now names the old DIR: removed by the destructor.
    return;
  }
  // No exchange on this file system: the carried folders go back, and the files are moved
  // one by one (each rename atomic).
  for (const std::string& f : carried_folders) fs::rename(staging_ / f, target_ / f, ec);
  for (const std::string& f : made) {
    fs::rename(staging_ / f, target_ / f, ec);
    if (ec) {
      throw Error("cannot move '" + f + "' into '" + target_.string() + "': " + ec.message());
    }
  }
  for (const std::string& f : replaced) {
    if (!contains(made, f)) fs::remove(target_ / f, ec);
  }
}

}  // namespace anisofit
