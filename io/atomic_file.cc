#include "io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/error.h"

namespace anisofit {
namespace {

std::string make_temp_name(const std::string& destination) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path dest(destination);
  const std::string name = "." + dest.filename().string() + ".tmp-" + std::to_string(getpid()) +
                           "-" + std::to_string(counter++);
  return (dest.parent_path() / name).string();
}

}  // namespace

AtomicPath::AtomicPath(std::string destination)
    : destination_(std::move(destination)), temp_(make_temp_name(destination_)) {
  const std::filesystem::path parent = std::filesystem::path(destination_).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw Error("cannot write '" + destination_ + "': directory '" + parent.string() +
                "' does not exist");
  }
}

AtomicPath::~AtomicPath() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicPath::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, destination_, ec);
  if (ec) {
    std::remove(temp_.c_str());
    throw Error("cannot write '" + destination_ + "': " + ec.message());
  }
  committed_ = true;
}

void write_file_atomically(const std::string& destination,
                           const std::function<void(std::ostream&)>& writer) {
  AtomicPath path(destination);
  {
    std::ofstream out(path.temp_path(), std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write '" + destination + "': cannot create a file there");
    writer(out);
    out.flush();
    if (!out) throw Error("cannot write '" + destination + "': write failed (disk full?)");
  }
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

}  // namespace anisofit
