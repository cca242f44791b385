// The tasks of a comparison and the threads that run them (fit/compare_schedule.h makes the
// tasks; this runs them).
//
// A task is ready once every task it waits for has ended; a free thread takes the ready task
// of lowest rank (the first added among equals). The threads are parts of one parallel_for
// (core/parallel.h), so a call from inside another parallel_for runs every task on the calling
// thread. The first exception a task (or the progress callback) throws stops the handing out
// of tasks and is rethrown by run() once the running ones have ended.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <vector>

#include "fit/selection.h"

namespace anisofit {

class TaskRunner {
 public:
  struct Task {
    CompareTask what;
    int rank = 0;
    std::function<void()> body;
    // Called under the runner's lock once the body has returned, before any task waiting for
    // this one can start; may report events through emit().
    std::function<void()> ended;
    // Asked under the runner's lock when the task is ready: true ends it at once, without
    // running its body or `ended` and without events.
    std::function<bool()> skip;
    std::vector<int> dependents;
    int waiting = 0;
    bool started = false;
  };

  // `progress` (may be empty) hears every task start and end (kStarted, kFinished) and what
  // emit() reports. `interrupted` (may be empty) is also asked, every 50 ms, by a thread that
  // waits for a task to become ready: on a thread that waits, as on one that fits, a request
  // to stop is seen at once (the Python module's hook reads signals on the calling thread
  // only). Both must outlive the runner.
  TaskRunner(const std::function<void(const CompareEvent&)>& progress,
             const std::function<bool()>& interrupted)
      : progress_(progress), interrupted_(interrupted) {}

  // Adds a task that waits for the tasks `after` (ids add() returned); returns its id.
  int add(Task task, const std::vector<int>& after = {});

  // Reports an event with the current running tasks and counts (call under the lock, that is
  // from a task's `ended`).
  void emit(CompareEvent e);

  // Runs every task on `threads` threads (0: every hardware thread) and returns when all have
  // ended or, after an exception, when the running ones have: it rethrows the first.
  void run(int threads);

  int candidates = 0, candidates_done = 0, folds = 0;  // for the events

 private:
  void fail(std::exception_ptr e);
  int next_ready() const;
  void work();

  const std::function<void(const CompareEvent&)>& progress_;
  const std::function<bool()>& interrupted_;
  std::vector<Task> tasks_;
  std::vector<int> running_;  // oldest first
  std::exception_ptr error_;
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace anisofit
