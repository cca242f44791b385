#include "fit/task_runner.h"

#include <algorithm>
#include <chrono>

#include "core/interrupt.h"
#include "core/parallel.h"

namespace anisofit {
namespace {

CompareEvent task_event(CompareEvent::Kind kind, const CompareTask& task) {
  CompareEvent e;
  e.kind = kind;
  e.task = task;
  return e;
}

}  // namespace

int TaskRunner::add(Task task, const std::vector<int>& after) {
  const int id = static_cast<int>(tasks_.size());
  task.waiting = static_cast<int>(after.size());
  for (int a : after) tasks_[a].dependents.push_back(id);
  tasks_.push_back(std::move(task));
  return id;
}

void TaskRunner::emit(CompareEvent e) {
  if (!progress_) return;
  e.running.clear();
  for (int id : running_) e.running.push_back(tasks_[id].what);
  e.candidates = candidates;
  e.candidates_done = candidates_done;
  e.folds = folds;
  try {
    progress_(e);
  } catch (...) {
    fail(std::current_exception());
  }
}

void TaskRunner::run(int threads) {
  if (tasks_.empty()) return;
  if (threads <= 0) threads = hardware_threads();
  threads = std::max(1, std::min<int>(threads, static_cast<int>(tasks_.size())));
  parallel_for(threads, threads, [&](int) { work(); });
  if (error_) std::rethrow_exception(error_);
}

void TaskRunner::fail(std::exception_ptr e) {
  if (!error_) error_ = e;
}

int TaskRunner::next_ready() const {
  int best = -1;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const Task& t = tasks_[i];
    if (t.started || t.waiting > 0) continue;
    if (best < 0 || t.rank < tasks_[best].rank) best = static_cast<int>(i);
  }
  return best;
}

void TaskRunner::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const int id = error_ ? -1 : next_ready();
    if (id < 0) {
      if (running_.empty()) return;  // every task has ended, or none more will start
      if (!interrupted_) {
        wake_.wait(lock);
        continue;
      }
      wake_.wait_for(lock, std::chrono::milliseconds(50));
      lock.unlock();
      const bool stop = interrupted_();
      lock.lock();
      if (stop) fail(std::make_exception_ptr(Interrupted()));
      continue;
    }
    Task& t = tasks_[id];
    t.started = true;
    if (t.skip && t.skip()) {
      for (int d : t.dependents) --tasks_[d].waiting;
      continue;
    }
    running_.push_back(id);
    emit(task_event(CompareEvent::Kind::kStarted, t.what));
    lock.unlock();
    std::exception_ptr error;
    try {
      t.body();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    running_.erase(std::find(running_.begin(), running_.end(), id));
    emit(task_event(CompareEvent::Kind::kFinished, t.what));
    if (error) {
      fail(error);
    } else {
      if (t.ended) t.ended();
      for (int d : t.dependents) --tasks_[d].waiting;
    }
    wake_.notify_all();
  }
}

}  // namespace anisofit
