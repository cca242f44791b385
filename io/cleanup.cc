#include "io/cleanup.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include "io/staged_dir.h"

namespace anisofit {
namespace {

constexpr const char* kMarker = ".anisofit-partial-";
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;

struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 file, 3 directory
  char path[kPathBytes];
};
std::array<Slot, kSlots> g_slots;

// Removes `name` in the folder `dir_fd` and, for a folder, everything in it, using system
// calls only (no allocation), so that it may run in a signal handler.
void remove_tree(int dir_fd, const char* name, int depth) {
  if (::unlinkat(dir_fd, name, 0) == 0 || errno == ENOENT) return;
  if (depth > 16) return;
  const int fd = ::openat(dir_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buffer[4096];
  for (int pass = 0; pass < 64; ++pass) {
    bool removed_any = false, empty = true;
    ::lseek(fd, 0, SEEK_SET);
    while (true) {
      const ssize_t n = ::getdents64(fd, buffer, sizeof buffer);
      if (n <= 0) break;
      for (ssize_t offset = 0; offset < n;) {
        const auto* entry = reinterpret_cast<const struct dirent64*>(buffer + offset);
        offset += entry->d_reclen;
        const char* child = entry->d_name;
        if (std::strcmp(child, ".") == 0 || std::strcmp(child, "..") == 0) continue;
        empty = false;
        remove_tree(fd, child, depth + 1);
        removed_any = true;
      }
    }
    if (empty || !removed_any) break;
  }
  ::close(fd);
  ::unlinkat(dir_fd, name, AT_REMOVEDIR);
}

void remove_registered() {
  for (Slot& slot : g_slots) {
    const int state = slot.state.load();
    if (state == 2) ::unlink(slot.path);
    if (state == 3) remove_tree(AT_FDCWD, slot.path, 0);
  }
}

std::atomic<int> g_holds{0};
std::atomic<int> g_pending{0};  // a signal that arrived under a hold, or 0

void on_fatal_signal(int sig) {
  const int saved = errno;
  if (g_holds.load() > 0) {
    g_pending.store(sig);
    errno = saved;
    return;
  }
  remove_registered();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
  errno = saved;
}

bool process_is_gone(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// The PID in ".NAME.anisofit-partial-PID-N", or -1.
long partial_pid(const std::string& name) {
  if (!is_partial_name(name)) return -1;
  const std::size_t at = name.rfind(kMarker) + std::strlen(kMarker);
  long pid = 0;
  for (std::size_t i = at; i < name.size() && name[i] != '-'; ++i) pid = pid * 10 + (name[i] - '0');
  return pid;
}

}  // namespace

std::string partial_name_for(const std::string& destination) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path dest(destination);
  const std::string name = "." + dest.filename().string() + kMarker + std::to_string(::getpid()) +
                           "-" + std::to_string(counter++);
  return (dest.parent_path() / name).string();
}

bool is_partial_name(const std::string& name) {
  if (name.empty() || name[0] != '.') return false;
  const std::size_t at = name.rfind(kMarker);
  if (at == std::string::npos || at == 0) return false;
  std::size_t i = at + std::strlen(kMarker);
  const std::size_t pid_start = i;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
  if (i == pid_start || i >= name.size() || name[i] != '-') return false;
  const std::size_t n_start = ++i;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
  return i > n_start && i == name.size();
}

int register_debris(const std::string& path, bool is_directory) {
  if (path.size() + 1 > kPathBytes) return -1;
  for (int k = 0; k < kSlots; ++k) {
    int expected = 0;
    if (!g_slots[k].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[k].path, path.c_str(), path.size() + 1);
    g_slots[k].state.store(is_directory ? 3 : 2);
    return k;
  }
  return -1;
}

void unregister_debris(int slot) {
  if (slot >= 0 && slot < kSlots) g_slots[slot].state.store(0);
}

void install_cleanup_handlers() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // not SA_RESETHAND: a second signal under a hold is held off too
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
    ::sigaction(sig, &action, nullptr);
  }
}

SignalHold::SignalHold() { g_holds.fetch_add(1); }

SignalHold::~SignalHold() {
  if (g_holds.fetch_sub(1) != 1) return;
  const int sig = g_pending.exchange(0);
  if (sig != 0) on_fatal_signal(sig);
}

void test_stop_point(const char* step) {
  const char* at = std::getenv("ANISOFIT_TEST_STOP_AT");
  if (at != nullptr && std::strcmp(at, step) == 0) ::raise(SIGSTOP);
}

int clean_leftovers(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = folder.empty() ? fs::path(".") : fs::path(folder);
  // First the swaps of report folders a dead process left half done: their staging folders
  // may hold the user's entries, so they are settled, never removed (io/staged_dir.h).
  // Settling moves entries with renames that cannot replace anything, so it is safe beside
  // another run settling the same leftovers, or committing into the same folder.
  std::vector<fs::path> journals, partials;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    long pid = -1;
    if (is_swap_journal_name(name, &pid)) {
      if (process_is_gone(pid)) journals.push_back(it->path());
    } else if (process_is_gone(partial_pid(name))) {
      partials.push_back(it->path());
    }
  }
  int removed = 0;
  for (const fs::path& j : journals) recover_interrupted_swap(j.string());
  for (const fs::path& p : partials) {
    // A staging folder whose journal is still there was not settled: leave it.
    std::string name = p.filename().string();
    name.replace(name.rfind(kMarker), std::strlen(kMarker), ".anisofit-swap-");
    std::error_code e;
    if (fs::exists(fs::symlink_status(p.parent_path() / name, e))) continue;
    if (fs::remove_all(p, e) > 0 && !e) ++removed;
  }
  return removed;
}

}  // namespace anisofit
