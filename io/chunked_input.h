// A text file read in large chunks and parsed in place, on many threads where it can be: the
// operating-system side of the CSV reader (io/csv.cc), apart from the format.
//
//   LineSource       the file (a regular file, a FIFO, standard input) read 8 MiB at a time,
//                    handed out as lines or as blocks of whole lines
//   split_at_lines   a block cut at line ends into runs, one per piece of work for the threads
//   populate_ahead   the pages of an array's reserved room provided before they are written
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "io/sha256.h"

namespace anisofit {

// Physical lines of a file, without their "\n" or "\r\n". A returned view is valid until
// the next call.
class LineSource {
 public:
  // "-" reads standard input; a FIFO without a writer is waited for, saying so on standard
  // error. Throws Error for a directory or a file that cannot be opened.
  explicit LineSource(const std::string& path);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  // Every byte of the file, as it is read, also goes to *hash: the file's SHA-256 without
  // reading it a second time, once the whole file has been read through this source. Called
  // before the first line is taken (the bytes already buffered are given first).
  void hash_into(Sha256* hash) {
    hash_ = hash;
    if (end_ > 0) hash_->update(buffer_.data(), end_);
  }

  // The next line (a UTF-8 byte order mark removed from the first), and whether a line end
  // followed it; false at the end of the file. Throws Error for a line longer than 64 MiB or
  // a read that fails.
  bool next(std::string_view* line, bool* ended_by_newline) {
    while (true) {
      const char* start = buffer_.data() + begin_;
      const void* nl = std::memchr(start, '\n', end_ - begin_);
      if (nl != nullptr) {
        const std::size_t len = static_cast<const char*>(nl) - start;
        emit(start, len, len + 1, true, line, ended_by_newline);
        return true;
      }
      if (eof_) {
        if (begin_ == end_) return false;
        emit(start, end_ - begin_, end_ - begin_, false, line, ended_by_newline);
        return true;
      }
      fill();
    }
  }

  // All the complete lines now buffered, reading more when there is none, with their line
  // ends; at the end of the file, the last line even without its line end. The caller
  // splits the lines and strips their "\r" itself (a byte order mark is only looked for by
  // next(), on the first line), and reports how many there were with add_lines() before
  // the next call, so that a "line too long" error names the right line. The view is valid
  // until the next call.
  bool next_block(std::string_view* block) {
    if (ahead_ready_) take_ahead();
    while (true) {
      const char* start = buffer_.data() + begin_;
      const void* last_nl = memrchr(start, '\n', end_ - begin_);
      std::size_t len = 0;
      if (last_nl != nullptr) {
        len = static_cast<const char*>(last_nl) - start + 1;
      } else if (eof_) {
        if (begin_ == end_) return false;
        len = end_ - begin_;
      } else {
        fill();
        continue;
      }
      *block = std::string_view(start, len);
      begin_ += len;
      consumed_ += len;
      return true;
    }
  }
  void add_lines(std::size_t n) { line_number_ += n; }

  // Reads the next chunk now, into a second buffer, so that another thread can read while
  // the block last handed out is parsed (it stays valid); the next next_block() starts from
  // it, and throws there what reading threw. No other call may run meanwhile.
  void read_ahead();

  std::size_t line_number() const { return line_number_; }
  std::uint64_t bytes_consumed() const { return consumed_; }
  std::uint64_t file_size() const { return file_size_; }  // 0 when unknown
  // A regular file (not a pipe, terminal or device), standard input included.
  bool is_regular_file() const { return regular_; }

 private:
  void emit(const char* start, std::size_t len, std::size_t advance, bool newline,
            std::string_view* line, bool* ended_by_newline) {
    if (len > 0 && start[len - 1] == '\r') --len;
    if (line_number_ == 0 && len >= 3 && std::memcmp(start, "\xEF\xBB\xBF", 3) == 0) {
      start += 3, len -= 3;  // UTF-8 byte order mark
    }
    *line = std::string_view(start, len);
    *ended_by_newline = newline;
    begin_ += advance;
    consumed_ += advance;
    ++line_number_;
  }

  // Moves the unread bytes to the front, grows the buffer when they fill it (up to the
  // longest line allowed), and reads as much as fits; sets eof_ at the end of the file.
  void fill();
  // Makes the chunk read by read_ahead() the buffer (the unread bytes first).
  void take_ahead();

  std::string path_;
  std::FILE* file_ = nullptr;
  Sha256* hash_ = nullptr;
  std::vector<char> buffer_;
  std::vector<char> ahead_;  // read_ahead()'s buffer: the unread bytes, then the chunk
  std::size_t ahead_end_ = 0;
  bool ahead_ready_ = false, ahead_eof_ = false;
  std::exception_ptr ahead_error_;
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  std::size_t line_number_ = 0;
  std::uint64_t consumed_ = 0;
  std::uint64_t file_size_ = 0;
  bool regular_ = false;
};

// Splits `block` (whole lines) into at most `count` pieces of about equal size at line ends,
// in order; fewer when the block has fewer lines, none for an empty block. Piece k (from 1)
// ends after the first line end at or after byte cut_target(block.size(), count, k), the
// last piece at the end of the block.
std::vector<std::string_view> split_at_lines(std::string_view block, int count);
inline std::size_t cut_target(std::size_t size, int count, int k) {
  return size / static_cast<std::size_t>(count) * static_cast<std::size_t>(k);
}

// How many runs a block of `bytes` is split into for `threads` threads: one for one thread,
// else one per thread, or one per 512 KiB when that is more (enough runs that the threads
// finish a block together).
inline int run_count(std::size_t bytes, int threads) {
  constexpr std::size_t kRunBytes = std::size_t{512} << 10;
  if (threads <= 1) return 1;
  const std::size_t by_size = bytes / kRunBytes;
  return by_size > static_cast<std::size_t>(threads) ? static_cast<int>(by_size) : threads;
}

// Asks the kernel to provide now the pages of elements [from, to) of v's reserved capacity
// (beyond its size), so that growing v later writes to memory that is already there. Only
// advice, and only whole pages; nothing changes if it is refused.
void populate_ahead(std::vector<double>& v, std::size_t from, std::size_t to);

}  // namespace anisofit
