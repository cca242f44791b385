// Writing output files without ever leaving a half-written one behind.
//
// Output goes to a temporary file beside the destination (same directory, so the final
// rename is atomic on POSIX file systems); only commit() renames it into place. If the
// writer throws, or the object is destroyed uncommitted, the temporary file is removed and
// an existing destination is left untouched.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace anisofit {

class AtomicPath {
 public:
  explicit AtomicPath(std::string destination);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  // Where to write (for libraries that take a file name, e.g. OpenEXR or OpenCV).
  const std::string& temp_path() const { return temp_; }
  const std::string& destination() const { return destination_; }
  // Renames the temporary file onto the destination. Throws Error on failure.
  void commit();

 private:
  std::string destination_;
  std::string temp_;
  bool committed_ = false;
};

// Opens a temporary file, lets `writer` fill the stream, checks the stream, then renames.
// Throws Error naming the destination if anything fails.
void write_file_atomically(const std::string& destination,
                           const std::function<void(std::ostream&)>& writer);

// Creates a directory and its parents if missing. Throws Error if that fails.
void ensure_directory(const std::string& path);

}  // namespace anisofit
