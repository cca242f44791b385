// Temporary outputs that a killed run must not leave behind.
//
// Every temporary file or staging folder that has a name while it is being written is named
//   .NAME.anisofit-partial-PID-N
// beside its destination NAME (PID the writing process), and is registered here while it
// exists. On SIGINT, SIGTERM, SIGHUP or SIGPIPE the handlers installed by
// install_cleanup_handlers() remove every registered path (with async-signal-safe system calls
// only), then the signal is raised again with its default action, so the exit status is the
// usual one. A run killed by SIGKILL cannot clean up: the next run that writes into the same
// folder removes the leftovers whose process no longer exists (clean_leftovers).
#pragma once

#include <string>

namespace anisofit {

// The name of a temporary for `destination` (same folder): .NAME.anisofit-partial-PID-N.
std::string partial_name_for(const std::string& destination);

// True if `name` (a file name, no folder) is one partial_name_for makes.
bool is_partial_name(const std::string& name);

// Registers a path to remove on a fatal signal; returns a slot for unregister_debris, or -1
// when every slot is taken (the path is then only removed by its owner or the next run).
int register_debris(const std::string& path, bool is_directory);
void unregister_debris(int slot);

// Installs the signal handlers (once; later calls do nothing).
void install_cleanup_handlers();

// While at least one SignalHold lives (in any thread), the fatal signals of
// install_cleanup_handlers() are held off: a signal that arrives is remembered, and when the
// last hold ends it takes effect (the registered paths removed, the signal raised again), so
// a group of renames that must not be cut in two (a folder's swap, a pair of files committed
// together) runs to its end. SIGKILL cannot be held: such steps must also be recoverable by
// the next run (clean_leftovers).
class SignalHold {
 public:
  SignalHold();
  ~SignalHold();
  SignalHold(const SignalHold&) = delete;
  SignalHold& operator=(const SignalHold&) = delete;
};

// A named step of a commit, where a test can stop the process: when the environment variable
// ANISOFIT_TEST_STOP_AT equals `step`, the process stops itself (SIGSTOP) there, so that a
// test can send it a signal at exactly that step and continue it (SIGCONT). Only tests set
// the variable.
void test_stop_point(const char* step);

// Removes, in `folder`, the partial files and folders of processes that no longer run.
// Returns how many were removed. Errors are ignored (a leftover that cannot be removed stays).
int clean_leftovers(const std::string& folder);

}  // namespace anisofit
