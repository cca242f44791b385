#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <system_error>

#include "core/error.h"
#include "io/cleanup.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int e) { return std::generic_category().message(e); }

std::string named(const std::string& path, const std::string& what) {
  return what.empty() ? "'" + path + "'" : what + " '" + path + "'";
}

// The path a chain of symlinks ends at (which may not exist yet). Throws on a loop.
fs::path resolve_links(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::error_code ec;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) return p;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  throw Error("cannot write '" + path + "': too many levels of symbolic links");
}

fs::path folder_of(const fs::path& p) {
  return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

}  // namespace

void check_output_path(const std::string& path, const std::string& what) {
  if (path == "-") return;
  if (path.empty()) throw Error((what.empty() ? std::string("output") : what) + ": empty path");
  const fs::path target = resolve_links(path);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw Error("cannot write " + named(path, what) + ": is a directory");
    if (S_ISSOCK(st.st_mode)) throw Error("cannot write " + named(path, what) + ": is a socket");
    if (S_ISBLK(st.st_mode)) {
      throw Error("cannot write " + named(path, what) +
                  ": is a block device (anisofit writes only regular files, character devices "
                  "and FIFOs)");
    }
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      if (::access(target.c_str(), W_OK) != 0) {
        throw Error("cannot write " + named(path, what) + ": " + errno_text(errno));
      }
      return;
    }
    if (!S_ISREG(st.st_mode)) {
      throw Error("cannot write " + named(path, what) + ": not a regular file");
    }
  }
  if (!path.empty() && path.back() == '/') {
    throw Error("cannot write " + named(path, what) + ": names a directory, not a file");
  }
  const fs::path folder = folder_of(target);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw Error("cannot write " + named(path, what) + ": directory '" + folder.string() +
                "' does not exist");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw Error("cannot write " + named(path, what) + ": cannot create files in '" +
                folder.string() + "': " + errno_text(errno));
  }
}

bool is_stream_output(const std::string& path) {
  if (path == "-") return true;
  struct stat st {};
  if (::stat(resolve_links(path).c_str(), &st) != 0) return false;
  return S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode);
}

bool same_file(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-" || a.empty() || b.empty()) return false;
  struct stat a_st {
  }, b_st{};
  if (::stat(a.c_str(), &a_st) == 0 && ::stat(b.c_str(), &b_st) == 0) {
    return a_st.st_dev == b_st.st_dev && a_st.st_ino == b_st.st_ino;
  }
  std::error_code e1, e2;
  const fs::path ca = fs::weakly_canonical(resolve_links(a), e1);
  const fs::path cb = fs::weakly_canonical(resolve_links(b), e2);
  return !e1 && !e2 && ca == cb;
}

void refuse_output_over_input(const std::string& output, const std::string& input,
                              const std::string& what) {
  if (same_file(output, input)) {
    throw Error(what + " '" + output + "' is the input file '" + input +
                "': refusing to overwrite an input (choose another output path)");
  }
}

AtomicPath::AtomicPath(std::string destination) : destination_(std::move(destination)) {
  check_output_path(destination_);
  stream_ = is_stream_output(destination_);
  if (destination_ != "-") target_ = resolve_links(destination_).string();
  const fs::path folder = stream_ ? fs::temp_directory_path() : folder_of(target_);
  if (!stream_) clean_leftovers(folder.string());
  fd_ = ::open(folder.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
  if (fd_ >= 0) {
    const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
    if (::access(proc.c_str(), F_OK) == 0) {
      temp_ = proc;
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  // No O_TMPFILE here (or no /proc): a named temporary, removed on a fatal signal.
  named_temp_ =
      partial_name_for((folder / (stream_ ? "output" : fs::path(target_).filename())).string());
  const int fd = ::open(named_temp_.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int e = errno;
    named_temp_.clear();
    throw Error("cannot write '" + destination_ + "': cannot create a file in '" + folder.string() +
                "': " + errno_text(e));
  }
  ::close(fd);
  debris_slot_ = register_debris(named_temp_, false);
  temp_ = named_temp_;
}

AtomicPath::~AtomicPath() {
  if (fd_ >= 0) ::close(fd_);
  if (!named_temp_.empty()) ::unlink(named_temp_.c_str());
  unregister_debris(debris_slot_);
}

void AtomicPath::commit() {
  if (committed_) return;
  if (stream_) {
    commit_stream();
  } else {
    commit_regular();
  }
  committed_ = true;
}

void AtomicPath::commit_regular() {
  // An existing file keeps its permission bits.
  struct stat st {};
  const bool existed = ::stat(target_.c_str(), &st) == 0;
  if (existed) ::chmod(temp_.c_str(), st.st_mode & 07777);
  std::string from = named_temp_;
  int link_slot = -1;
  if (fd_ >= 0) {
    // Give the unnamed file a (partial) name, then rename that over the destination:
    // linkat cannot replace an existing file.
    from = partial_name_for(target_);
    if (::linkat(AT_FDCWD, temp_.c_str(), AT_FDCWD, from.c_str(), AT_SYMLINK_FOLLOW) != 0) {
      throw Error("cannot write '" + destination_ + "': " + errno_text(errno));
    }
    link_slot = register_debris(from, false);
  }
  if (::rename(from.c_str(), target_.c_str()) != 0) {
    const int e = errno;
    ::unlink(from.c_str());
    unregister_debris(link_slot);
    throw Error("cannot write '" + destination_ + "': " + errno_text(e));
  }
  unregister_debris(link_slot);
  if (from == named_temp_) named_temp_.clear();
}

void AtomicPath::commit_stream() {
  const int src = fd_ >= 0 ? ::dup(fd_) : ::open(named_temp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (src < 0) throw Error("cannot write '" + destination_ + "': " + errno_text(errno));
  int dst = 1;
  if (destination_ == "-") {
    std::cout.flush();
    std::fflush(stdout);
  } else {
    dst = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
    if (dst < 0) {
      const int e = errno;
      ::close(src);
      throw Error("cannot write '" + destination_ + "': " + errno_text(e));
    }
  }
  char buffer[1 << 16];
  off_t offset = 0;
  int error = 0;
  while (error == 0) {
    const ssize_t got = ::pread(src, buffer, sizeof buffer, offset);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) error = errno;
    if (got <= 0) break;
    offset += got;
    for (ssize_t done = 0; done < got && error == 0;) {
      const ssize_t put = ::write(dst, buffer + done, static_cast<size_t>(got - done));
      if (put < 0 && errno == EINTR) continue;
      if (put < 0) error = errno;
      if (put > 0) done += put;
    }
  }
  ::close(src);
  if (dst != 1 && ::close(dst) != 0 && error == 0) error = errno;
  if (error != 0) throw Error("cannot write '" + destination_ + "': " + errno_text(error));
}

FolderLock::FolderLock(const std::string& path_in_folder, const std::function<void()>& on_wait) {
  const fs::path folder = folder_of(resolve_links(path_in_folder));
  fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw Error("cannot lock folder '" + folder.string() + "': " + errno_text(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  if (errno == EWOULDBLOCK && on_wait) on_wait();
  while (::flock(fd_, LOCK_EX) != 0) {
    if (errno != EINTR) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      throw Error("cannot lock folder '" + folder.string() + "': " + errno_text(e));
    }
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

void write_temporary(const AtomicPath& path, const std::function<void(std::ostream&)>& writer) {
  const std::string& destination = path.destination();
  std::ofstream out(path.temp_path(), std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot write '" + destination + "': cannot create a file there");
  writer(out);
  out.flush();
  if (!out) throw Error("cannot write '" + destination + "': write failed (disk full?)");
}

void write_file_atomically(const std::string& destination,
                           const std::function<void(std::ostream&)>& writer) {
  AtomicPath path(destination);
  write_temporary(path, writer);
  path.commit();
}

void ensure_directory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path)) {
    throw Error("cannot create directory '" + path +
                "': " + (ec ? ec.message() : std::string("not a directory")));
  }
}

void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::string>& inputs) {
  for (const auto& [option, path] : outputs) {
    if (path.empty()) continue;
    check_output_path(path, option);
    for (const std::string& input : inputs) refuse_output_over_input(path, input, option);
  }
  for (std::size_t a = 0; a < outputs.size(); ++a) {
    for (std::size_t b = a + 1; b < outputs.size(); ++b) {
      if (outputs[a].second.empty() || outputs[b].second.empty()) continue;
      if ((outputs[a].second == "-" && outputs[b].second == "-") ||
          same_file(outputs[a].second, outputs[b].second)) {
        throw Error(outputs[a].first + " and " + outputs[b].first + " name the same file '" +
                    outputs[b].second + "'");
      }
    }
  }
}

}  // namespace anisofit
