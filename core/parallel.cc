#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace anisofit {
namespace {

thread_local bool in_parallel_part = false;

// A batch of parts shared by the caller and the workers that join it.
struct Batch {
  const std::function<void(int)>* fn = nullptr;
  int parts = 0;
  int max_helpers = 0;       // workers allowed to join (threads - 1)
  std::atomic<int> next{0};  // next part to hand out
  std::atomic<bool> failed{false};
  int joined = 0;            // workers that joined (guarded by the pool's mutex)
  int running = 0;           // workers still inside run() (guarded by the pool's mutex)
  std::exception_ptr error;  // first exception (guarded by error_mutex)
  std::mutex error_mutex;

  void run() {
    in_parallel_part = true;
    for (int part = next++; part < parts; part = next++) {
      if (failed.load(std::memory_order_relaxed)) continue;
      try {
        (*fn)(part);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    in_parallel_part = false;
  }
};

class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  void run(Batch& batch) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      grow(batch.max_helpers);
      // One batch at a time: a second caller waits for the first to finish.
      idle_.wait(lock, [&] { return current_ == nullptr; });
      current_ = &batch;
      ++generation_;
    }
    wake_.notify_all();
    batch.run();
    std::unique_lock<std::mutex> lock(mutex_);
    current_ = nullptr;  // no more workers may join this batch
    done_.wait(lock, [&] { return batch.running == 0; });
    idle_.notify_all();
  }

  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

 private:
  void grow(int helpers) {  // mutex_ held
    while (static_cast<int>(workers_.size()) < helpers) {
      workers_.emplace_back([this] { work(); });
    }
  }

  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    std::uint64_t seen = 0;  // the last batch generation this worker joined
    for (;;) {
      wake_.wait(lock, [&] {
        return stop_ || (current_ != nullptr && generation_ != seen &&
                         current_->joined < current_->max_helpers &&
                         current_->next.load() < current_->parts);
      });
      if (stop_) return;
      Batch* batch = current_;
      seen = generation_;
      ++batch->joined;
      ++batch->running;
      lock.unlock();
      batch->run();
      lock.lock();
      if (--batch->running == 0) done_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_, idle_;
  std::vector<std::thread> workers_;
  Batch* current_ = nullptr;
  std::uint64_t generation_ = 0;  // batches started; a Batch's address may repeat
  bool stop_ = false;
};

}  // namespace

int hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

void parallel_for(int parts, int threads, const std::function<void(int part)>& fn) {
  if (parts <= 0) return;
  if (threads <= 0) threads = hardware_threads();
  threads = std::min(threads, parts);
  if (threads == 1 || in_parallel_part) {
    for (int part = 0; part < parts; ++part) fn(part);
    return;
  }
  Batch batch;
  batch.fn = &fn;
  batch.parts = parts;
  batch.max_helpers = threads - 1;
  Pool::instance().run(batch);
  if (batch.error) std::rethrow_exception(batch.error);
}

int range_parts(std::size_t n) {
  return static_cast<int>(std::max<std::size_t>((n + kRangePart - 1) / kRangePart, 1));
}

void parallel_ranges(std::size_t n, int threads,
                     const std::function<void(int part, std::size_t begin, std::size_t end)>& fn) {
  parallel_for(range_parts(n), threads, [&](int part) {
    const std::size_t begin = static_cast<std::size_t>(part) * kRangePart;
    fn(part, begin, std::min(n, begin + kRangePart));
  });
}

}  // namespace anisofit
