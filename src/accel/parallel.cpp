#include "accel/parallel.h"

#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>
#include <tbb/version.h>
#include <xmmintrin.h>

namespace rowtrace {

void ParallelFor(int begin, int end, int grain, const std::function<void(int, int)>& body) {
  tbb::parallel_for(tbb::blocked_range<int>(begin, end, grain > 0 ? grain : 1),
                    [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
}

int ThreadSlot() { return tbb::this_task_arena::current_thread_index(); }

int ThreadSlots() { return tbb::this_task_arena::max_concurrency(); }

void RunLanes(int count, const std::function<void(int)>& lane) {
  tbb::task_arena arena(count);
  arena.execute([&] {
    // One task per lane, none split or merged, so that every lane gets a thread.
    tbb::parallel_for(
        tbb::blocked_range<int>(0, count, 1),
        [&](const tbb::blocked_range<int>& r) {
          for (int i = r.begin(); i != r.end(); ++i) lane(i);
        },
        tbb::simple_partitioner());
  });
}

void RunWithThreads(int threads, const std::function<void()>& work) {
  if (threads <= 0) return work();
  tbb::task_arena(threads).execute(work);
}

struct ThreadLimit::Impl {
  tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads)
    : impl_(new Impl{tbb::global_control(tbb::global_control::max_allowed_parallelism, threads)}) {}

ThreadLimit::~ThreadLimit() = default;

int PoolThreadCeiling() {
  // TBB reports a limit clamped to its ceiling while its workers' market exists, which an
  // initialised arena keeps alive.
  tbb::task_arena arena(1);
  arena.initialize();
  const tbb::global_control probe(tbb::global_control::max_allowed_parallelism, 1 << 24);
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

int ThreadLimit::Active() {
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

namespace {

void SetFlushToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

class FloatModeObserver : public tbb::task_scheduler_observer {
 public:
  FloatModeObserver() { observe(true); }
  ~FloatModeObserver() override { observe(false); }
  void on_scheduler_entry(bool) override { SetFlushToZero(); }
};

}  // namespace

struct FloatModeGuard::Impl {
  FloatModeObserver observer;
};

FloatModeGuard::FloatModeGuard() : impl_(new Impl) { SetFlushToZero(); }

FloatModeGuard::~FloatModeGuard() = default;

std::string ThreadPoolVersion() { return TBB_VERSION_STRING; }

int ThreadPoolDefaultThreads() { return tbb::info::default_concurrency(); }

}  // namespace rowtrace
