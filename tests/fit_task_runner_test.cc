// The runner of a comparison's tasks (fit/task_runner.h): the ready task of lowest rank first,
// a task only after every task it waits for, skipped tasks, the first exception, and a request
// to stop seen by a thread that waits.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/interrupt.h"
#include "fit/task_runner.h"

namespace anisofit {
namespace {

// What the tasks did, in the order they did it.
struct Log {
  std::mutex m;
  std::vector<std::string> lines;
  void add(const std::string& s) {
    std::lock_guard<std::mutex> lock(m);
    lines.push_back(s);
  }
  int index(const std::string& s) {
    std::lock_guard<std::mutex> lock(m);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i] == s) return static_cast<int>(i);
    }
    return -1;
  }
};

TaskRunner::Task logged(Log* log, const std::string& name, int rank) {
  TaskRunner::Task t;
  t.what = {CompareTask::Kind::kFit, name};
  t.rank = rank;
  t.body = [log, name] { log->add(name); };
  t.ended = [log, name] { log->add(name + " ended"); };
  return t;
}

const std::function<void(const CompareEvent&)> kSilent;
const std::function<bool()> kNeverStop;

// Property: on one thread, ready tasks run in rank order, ties in the order they were added.
TEST(TaskRunner, ReadyTaskOfLowestRankRunsFirst) {
  Log log;
  TaskRunner runner(kSilent, kNeverStop);
  runner.add(logged(&log, "c", 3));
  runner.add(logged(&log, "a", 1));
  runner.add(logged(&log, "b1", 2));
  runner.add(logged(&log, "b2", 2));
  runner.run(1);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"a", "a ended", "b1", "b1 ended", "b2", "b2 ended",
                                                 "c", "c ended"}));
}

// Property: on two threads, a task that waits for another starts after that one's body and
// `ended` have run, though its rank is lower than every other task's.
TEST(TaskRunner, ATaskStartsOnlyAfterEveryTaskItWaitsFor) {
  for (int trial = 0; trial < 20; ++trial) {
    Log log;
    TaskRunner runner(kSilent, kNeverStop);
    const int slow = runner.add(logged(&log, "first", 5));
    const int other = runner.add(logged(&log, "other", 4));
    runner.add(logged(&log, "after both", -10), {slow, other});
    runner.run(2);
    ASSERT_EQ(log.lines.size(), 6u);
    EXPECT_GT(log.index("after both"), log.index("first ended"));
    EXPECT_GT(log.index("after both"), log.index("other ended"));
  }
}

// Property: a task whose `skip` says true runs neither its body nor `ended` and reports no
// event, and the tasks waiting for it still run.
TEST(TaskRunner, ASkippedTaskRunsNothingAndReleasesItsDependents) {
  Log log;
  std::vector<std::string> events;
  const std::function<void(const CompareEvent&)> progress = [&](const CompareEvent& e) {
    events.push_back(std::string(e.kind == CompareEvent::Kind::kStarted ? "start " : "end ") +
                     e.task.label);
  };
  TaskRunner runner(progress, kNeverStop);
  TaskRunner::Task skipped = logged(&log, "skipped", 0);
  skipped.skip = [] { return true; };
  const int s = runner.add(std::move(skipped));
  runner.add(logged(&log, "dependent", 1), {s});
  runner.run(1);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"dependent", "dependent ended"}));
  EXPECT_EQ(events, (std::vector<std::string>{"start dependent", "end dependent"}));
}

// Property: the first exception a task throws is rethrown by run(), no task starts after it,
// and the throwing task's `ended` and dependents do not run.
TEST(TaskRunner, TheFirstExceptionStopsTheTasksAndIsRethrown) {
  Log log;
  TaskRunner runner(kSilent, kNeverStop);
  TaskRunner::Task bad = logged(&log, "bad", 0);
  bad.body = [&log] {
    log.add("bad");
    throw std::runtime_error("bad task");
  };
  const int b = runner.add(std::move(bad));
  runner.add(logged(&log, "after bad", 0), {b});
  runner.add(logged(&log, "later", 1));
  try {
    runner.run(1);
    FAIL() << "run() returned";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "bad task");
  }
  EXPECT_EQ(log.lines, (std::vector<std::string>{"bad"}));
}

// Property: while one thread's task runs, a thread with nothing ready asks `interrupted`, and
// a yes ends the run with Interrupted once the running task has returned (a task waiting for
// it may have started meanwhile: a fit asks `interrupted` itself). The running task returns
// only after the question was asked: no timing. (The second task makes the second thread.)
TEST(TaskRunner, AWaitingThreadSeesARequestToStop) {
  std::mutex m;
  std::condition_variable cv;
  bool asked = false;
  const std::function<bool()> interrupted = [&] {
    std::lock_guard<std::mutex> lock(m);
    asked = true;
    cv.notify_all();
    return true;
  };
  Log log;
  TaskRunner runner(kSilent, interrupted);
  TaskRunner::Task running = logged(&log, "running", 0);
  running.body = [&] {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return asked; });
    log.add("running");
  };
  const int r = runner.add(std::move(running));
  runner.add(logged(&log, "waiting", 1), {r});
  EXPECT_THROW(runner.run(2), Interrupted);
  EXPECT_NE(log.index("running"), -1);
}

// Property: every event lists the tasks running after it, oldest first, and the counts the
// runner was given.
TEST(TaskRunner, EventsCarryTheRunningTasksAndTheCounts) {
  std::vector<CompareEvent> events;
  const std::function<void(const CompareEvent&)> progress = [&](const CompareEvent& e) {
    events.push_back(e);
  };
  Log log;
  TaskRunner runner(progress, kNeverStop);
  runner.candidates = 3, runner.folds = 2;
  runner.add(logged(&log, "one", 0));
  runner.run(1);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, CompareEvent::Kind::kStarted);
  ASSERT_EQ(events[0].running.size(), 1u);
  EXPECT_EQ(events[0].running[0].label, "one");
  EXPECT_EQ(events[1].kind, CompareEvent::Kind::kFinished);
  EXPECT_TRUE(events[1].running.empty());
  EXPECT_EQ(events[1].candidates, 3);
  EXPECT_EQ(events[1].folds, 2);
}

}  // namespace
}  // namespace anisofit
