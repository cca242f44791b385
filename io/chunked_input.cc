#include "io/chunked_input.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <iostream>
#include <system_error>
#include <utility>

#include "core/error.h"

namespace anisofit {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{8} << 20;     // read size
constexpr std::size_t kMaxLineBytes = std::size_t{64} << 20;  // refuse longer lines

// Opens a FIFO for reading. open(2) would wait, silently, for a process to open it for
// writing; so it is opened without waiting, and when no process has it open for writing (a
// read then returns end of file, not "try again"), a line on standard error says what the
// run waits for before it waits (poll: until bytes come, or a writer comes and goes). A byte
// read while finding out is put in *first. Returns a blocking stream.
std::FILE* open_fifo(const std::string& path, std::string* first) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw Error("cannot read '" + path + "': " + std::generic_category().message(errno));
  struct pollfd p {
    fd, POLLIN, 0
  };
  if (::poll(&p, 1, 0) == 0) {  // nothing to read yet: is anyone writing?
    char byte = 0;
    const ssize_t n = ::read(fd, &byte, 1);
    if (n == 1) first->push_back(byte);
    if (n == 0) {  // no writer
      std::cerr << "anisofit: waiting for a writer on FIFO '" << path << "'" << std::endl;
      while (::poll(&p, 1, -1) < 0 && errno == EINTR) {
      }
    }
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::FILE* file = ::fdopen(fd, "rb");
  if (file == nullptr) {
    const int e = errno;
    ::close(fd);
    throw Error("cannot read '" + path + "': " + std::generic_category().message(e));
  }
  return file;
}

}  // namespace

LineSource::LineSource(const std::string& path) : path_(path) {
  std::error_code ec;
  if (path != "-" && std::filesystem::is_directory(path, ec)) {
    throw Error("cannot read '" + path + "': is a directory, not a sample file");
  }
  struct stat named {};
  std::string first;  // a byte read from a FIFO while opening it
  if (path == "-") {
    file_ = stdin;
  } else if (::stat(path.c_str(), &named) == 0 && S_ISFIFO(named.st_mode)) {
    file_ = open_fifo(path, &first);
  } else {
    file_ = std::fopen(path.c_str(), "rb");
  }
  if (file_ == nullptr) {
    throw Error("cannot read '" + path + "': " + std::generic_category().message(errno));
  }
  std::setvbuf(file_, nullptr, _IONBF, 0);  // we buffer ourselves
  struct stat st {};
  regular_ = ::fstat(fileno(file_), &st) == 0 && S_ISREG(st.st_mode);
  // What is left to read of a regular file (standard input may be part read), from which
  // the reader reserves the Dataset once.
  const off_t at = regular_ ? ::lseek(fileno(file_), 0, SEEK_CUR) : -1;
  file_size_ = at >= 0 && st.st_size > at ? static_cast<std::uint64_t>(st.st_size - at) : 0;
  // A small file gets a small buffer (fill() grows it for a longer line).
  buffer_.resize(file_size_ > 0 && file_size_ < kChunkBytes
                     ? std::max<std::size_t>(4096, static_cast<std::size_t>(file_size_) + 1)
                     : kChunkBytes);
  std::copy(first.begin(), first.end(), buffer_.begin());
  end_ = first.size();
}

LineSource::~LineSource() {
  if (file_ != stdin) std::fclose(file_);
}

void LineSource::fill() {
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buffer_.size()) {
    if (buffer_.size() >= kMaxLineBytes) {
      throw Error(path_ + ":" + std::to_string(line_number_ + 1) +
                  ":1: line longer than 64 MiB (not a sample file?)");
    }
    buffer_.resize(buffer_.size() * 2);
  }
  const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
  if (hash_ != nullptr && got > 0) hash_->update(buffer_.data() + end_, got);
  if (got == 0) {
    if (std::ferror(file_)) {
      throw Error("cannot read '" + path_ + "': " + std::generic_category().message(errno));
    }
    eof_ = true;
  }
  end_ += got;
}

void LineSource::read_ahead() {
  if (eof_ || ahead_ready_) return;
  ahead_ready_ = true;
  try {
    const std::size_t rest = end_ - begin_;  // a partial line, shorter than the buffer
    ahead_.resize(buffer_.size());
    std::memcpy(ahead_.data(), buffer_.data() + begin_, rest);
    const std::size_t got = std::fread(ahead_.data() + rest, 1, ahead_.size() - rest, file_);
    if (hash_ != nullptr && got > 0) hash_->update(ahead_.data() + rest, got);
    if (got == 0 && std::ferror(file_)) {
      throw Error("cannot read '" + path_ + "': " + std::generic_category().message(errno));
    }
    ahead_eof_ = got == 0;
    ahead_end_ = rest + got;
  } catch (...) {
    ahead_error_ = std::current_exception();
  }
}

void LineSource::take_ahead() {
  ahead_ready_ = false;
  if (ahead_error_) std::rethrow_exception(std::exchange(ahead_error_, nullptr));
  buffer_.swap(ahead_);
  begin_ = 0;
  end_ = ahead_end_;
  eof_ = ahead_eof_;
}

std::vector<std::string_view> split_at_lines(std::string_view block, int count) {
  std::vector<std::string_view> pieces;
  std::size_t from = 0;
  for (int k = 1; k <= count && from < block.size(); ++k) {
    std::size_t to = block.size();
    if (k < count) {
      const std::size_t nl = block.find('\n', std::max(from, cut_target(block.size(), count, k)));
      if (nl != std::string_view::npos) to = nl + 1;
    }
    pieces.push_back(block.substr(from, to - from));
    from = to;
  }
  return pieces;
}

void populate_ahead(std::vector<double>& v, std::size_t from, std::size_t to) {
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t kPage = 4096;
  to = std::min(to, v.capacity());
  if (from >= to) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data() + from);
  const auto end = reinterpret_cast<std::uintptr_t>(v.data() + to);
  const std::uintptr_t first = (begin + kPage - 1) & ~(kPage - 1);
  const std::uintptr_t last = end & ~(kPage - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);
#else
  (void)v, (void)from, (void)to;
#endif
}

}  // namespace anisofit
